// SPDX-License-Identifier: BSD-3-Clause
#include "model/camera.h"

#include "data/error.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace slabcast {
namespace {

bool isFinite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string str(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

std::string str(const glm::dvec3& v) {
    return "(" + str(v.x) + ", " + str(v.y) + ", " + str(v.z) + ")";
}

// Below this sine of the angle between up and the view direction, up no longer defines a roll.
constexpr double kMinUpSine = 1e-9;

glm::dvec3 axisDirection(ViewAxis axis) {
    switch (axis) {
    case ViewAxis::PlusX:
        return {1, 0, 0};
    case ViewAxis::MinusX:
        return {-1, 0, 0};
    case ViewAxis::PlusY:
        return {0, 1, 0};
    case ViewAxis::MinusY:
        return {0, -1, 0};
    case ViewAxis::PlusZ:
        return {0, 0, 1};
    case ViewAxis::MinusZ:
        return {0, 0, -1};
    }
    return {0, 0, -1};
}

} // namespace

void Camera::validate() const {
    if (!isFinite(eye) || !isFinite(centre) || !isFinite(up))
        throw RangeError("camera eye " + str(eye) + ", centre " + str(centre) + " and up " + str(up) +
                         " must be finite");
    if (eye == centre)
        throw RangeError("camera eye equals its centre " + str(centre) + ": no view direction");
    if (!(viewAngle > 0.0 && viewAngle < 180.0))
        throw RangeError("camera view angle " + str(viewAngle) + " degrees outside (0, 180)");
    if (!(parallelScale > 0.0 && std::isfinite(parallelScale)))
        throw RangeError("camera parallel scale " + str(parallelScale) + " outside (0, inf)");
    const double upLength = glm::length(up);
    if (!(upLength > 0.0)) throw RangeError("camera up vector is zero");
    const glm::dvec3 dir = glm::normalize(centre - eye);
    if (glm::length(glm::cross(dir, up / upLength)) < kMinUpSine)
        throw RangeError("camera up " + str(up) + " is parallel to the view direction " + str(dir));
}

glm::dvec3 Camera::viewDirection() const {
    validate();
    return glm::normalize(centre - eye);
}

double Camera::distance() const {
    return glm::length(centre - eye);
}

glm::dmat4 Camera::viewMatrix() const {
    validate();
    return glm::lookAt(eye, centre, up);
}

glm::dmat4 Camera::projectionMatrix(double aspect, double nearDistance, double farDistance) const {
    validate();
    if (!(aspect > 0.0 && std::isfinite(aspect)))
        throw RangeError("aspect ratio " + str(aspect) + " outside (0, inf)");
    if (!(std::isfinite(nearDistance) && std::isfinite(farDistance) && nearDistance < farDistance))
        throw RangeError("near distance " + str(nearDistance) + " must be below far distance " +
                         str(farDistance));
    if (projection == Projection::Perspective) {
        if (!(nearDistance > 0.0))
            throw RangeError("perspective near distance " + str(nearDistance) + " outside (0, far)");
        return glm::perspective(glm::radians(viewAngle), aspect, nearDistance, farDistance);
    }
    const double h = parallelScale, w = parallelScale * aspect;
    return glm::ortho(-w, w, -h, h, nearDistance, farDistance);
}

NearFar Camera::nearFar(const Bounds& bounds) const {
    const glm::dmat4 view = viewMatrix();
    const double d = distance();
    if (bounds.isEmpty()) return {d / 1000.0, 2.0 * d};
    // View-space depth of the eight corners; the box is convex, so its depth range is theirs.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 corner((i & 1) ? bounds.max.x : bounds.min.x, (i & 2) ? bounds.max.y : bounds.min.y,
                                (i & 4) ? bounds.max.z : bounds.min.z);
        const double depth = -(view * glm::dvec4(corner, 1.0)).z; // distance in front of the eye
        lo = std::min(lo, depth);
        hi = std::max(hi, depth);
    }
    // The margin also separates near and far for a box that is flat along the view direction.
    const double margin = 1e-6 * std::max({hi - lo, bounds.diagonal(), d});
    double nearDistance = lo - margin, farDistance = hi + margin;
    if (projection == Projection::Perspective) {
        constexpr double kMinNearRatio = 1e-4;
        if (farDistance <= 0.0) return {d / 1000.0, 2.0 * d}; // all behind the eye: nothing to see
        nearDistance = std::max(nearDistance, kMinNearRatio * farDistance);
    }
    return {nearDistance, farDistance};
}

void Camera::frame(const Bounds& bounds, double aspect) {
    const glm::dvec3 dir = viewDirection();
    const glm::dvec3 c = bounds.isEmpty() ? glm::dvec3(0.0) : bounds.centre();
    double radius = 0.5 * bounds.diagonal();
    if (!(radius > 0.0)) radius = 1.0;
    // A picture narrower than high is limited by its width: the horizontal half-angle is smaller.
    const double narrow = std::isfinite(aspect) && aspect > 0.0 ? std::min(1.0, aspect) : 1.0;
    const double halfAngle = std::atan(narrow * std::tan(0.5 * glm::radians(viewAngle)));
    // Perspective: the bounding sphere touches the view cone's narrower limits. Orthographic: the eye only
    // needs to stay outside the sphere so that near > 0 is possible.
    const double dist = projection == Projection::Perspective ? radius / std::sin(halfAngle) : 2.0 * radius;
    centre = c;
    eye = c - dir * dist;
    parallelScale = radius / narrow;
}

Camera Camera::axisView(const Bounds& bounds, ViewAxis axis, Projection projection, double viewAngle,
                        double aspect) {
    Camera camera;
    camera.projection = projection;
    camera.viewAngle = viewAngle;
    const glm::dvec3 dir = axisDirection(axis);
    camera.up = dir.z != 0.0 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    camera.centre = glm::dvec3(0.0);
    camera.eye = -dir;
    camera.frame(bounds, aspect);
    return camera;
}

Camera Camera::isometric(const Bounds& bounds, Projection projection, double viewAngle, double aspect) {
    Camera camera;
    camera.projection = projection;
    camera.viewAngle = viewAngle;
    camera.up = {0, 0, 1};
    camera.centre = glm::dvec3(0.0);
    camera.eye = glm::dvec3(1.0);
    camera.frame(bounds, aspect);
    return camera;
}

std::string_view viewAxisName(ViewAxis axis) {
    switch (axis) {
    case ViewAxis::PlusX:
        return "+x";
    case ViewAxis::MinusX:
        return "-x";
    case ViewAxis::PlusY:
        return "+y";
    case ViewAxis::MinusY:
        return "-y";
    case ViewAxis::PlusZ:
        return "+z";
    case ViewAxis::MinusZ:
        return "-z";
    }
    return "?";
}

} // namespace slabcast
