// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <string_view>

namespace slabcast {

enum class Projection { Orthographic, Perspective };

/// The six views along a coordinate axis: `PlusX` looks along +x (the eye is on the -x side).
enum class ViewAxis { PlusX, MinusX, PlusY, MinusY, PlusZ, MinusZ };

/// Distances from the eye along the view direction, in data units, for a projection matrix.
struct NearFar {
    double nearDistance = 0.0;
    double farDistance = 0.0;
};

/// A pinhole or parallel camera in absolute (double) data coordinates. View space is right-handed with the
/// eye at the origin, looking along -z, y up (as glm::lookAt). A plain value: set the members, then call
/// validate() or any of the matrix functions, which validate first.
class Camera {
  public:
    glm::dvec3 eye{0.0, 0.0, 1.0};
    glm::dvec3 centre{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double viewAngle = 30.0; ///< vertical view angle in degrees, in (0, 180); perspective only
    Projection projection = Projection::Perspective;
    double parallelScale = 1.0; ///< half the view height in data units, > 0; orthographic only

    /// Throws RangeError when eye == centre, up is zero or parallel to the view direction, the view angle is
    /// outside (0, 180), the parallel scale is not > 0, or any member is not finite.
    void validate() const;

    /// Unit vector from the eye towards the centre. Throws RangeError as validate().
    glm::dvec3 viewDirection() const;
    /// Distance from the eye to the centre, in data units (> 0 for a valid camera).
    double distance() const;

    /// Data coordinates -> view space (eye at the origin, looking along -z). The centre maps to
    /// (0, 0, -distance()). Throws RangeError as validate().
    glm::dmat4 viewMatrix() const;

    /// View space -> clip space (OpenGL conventions, depth in [-1, 1]). `aspect` is width / height (> 0);
    /// near and far are distances along the view direction with near < far, and near > 0 for a
    /// perspective camera (an orthographic one accepts near <= 0). Throws RangeError otherwise.
    glm::dmat4 projectionMatrix(double aspect, double nearDistance, double farDistance) const;

    /// Tight near and far distances that keep every corner of `bounds` (data coordinates) inside, with a
    /// margin of 1e-6 of the depth range against rounding. Perspective: near is clamped to at least 1e-4 of
    /// far (the eye may be inside the box), and a box wholly behind the eye gets a small valid range.
    /// Orthographic: near may be negative. An empty box gives (distance / 1000, 2 distance).
    /// Throws RangeError as validate().
    NearFar nearFar(const Bounds& bounds) const;

    /// A camera looking along `axis` at the centre of `bounds`, framing its bounding sphere in a picture of
    /// width / height `aspect`: for a perspective camera the eye is far enough for the sphere to fit the view
    /// angle (vertical) and, when the picture is narrower than high, the horizontal angle it gives; for an
    /// orthographic one the parallel scale (half the height) is the sphere's radius, divided by the aspect
    /// when that is below 1. Up is +z for the x and y views and +y for the z views. An empty or single-point
    /// box is framed as a sphere of radius 1. Throws RangeError for a view angle outside (0, 180).
    static Camera axisView(const Bounds& bounds, ViewAxis axis, Projection projection = Projection::Perspective,
                           double viewAngle = 30.0, double aspect = 1.0);

    /// A camera looking along (-1, -1, -1) (the eye towards the +x +y +z corner), up +z, framing `bounds`
    /// as axisView() does.
    static Camera isometric(const Bounds& bounds, Projection projection = Projection::Perspective,
                            double viewAngle = 30.0, double aspect = 1.0);

    /// Keeps the view direction, up, projection and angle, and moves the eye and centre (and sets the
    /// parallel scale) to frame `bounds` as axisView() does for a picture of width / height `aspect`.
    /// Throws RangeError as validate().
    void frame(const Bounds& bounds, double aspect = 1.0);
};

/// "+x", "-x", "+y", "-y", "+z", "-z".
std::string_view viewAxisName(ViewAxis axis);

} // namespace slabcast
