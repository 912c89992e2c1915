// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <span>
#include <vector>

namespace slabcast {

/// How the points of a slab reach its mid-plane: along the view rays through the eye (perspective, so
/// that their screen positions do not move) or along the view axis z (orthographic).
enum class SlabProjection { Orthographic, Perspective };

/// The 8 corners of the axis-aligned box [lo, hi] in data coordinates. Corner i takes x from hi when bit 0
/// of i is set (lo otherwise), y from bit 1 and z from bit 2; planeBoxPolygon expects this order after the
/// corners have been transformed to view space. Does not check lo <= hi.
std::array<glm::dvec3, 8> boxCorners(const glm::dvec3& lo, const glm::dvec3& hi);

/// The polygon where the plane z = planeZ (view space) cuts the box whose 8 corners, in the order of
/// boxCorners, are given in view space (the image of a data-space box under a rigid or similarity view
/// transform, so the box stays a parallelepiped). Returns the x, y of the vertices on that plane:
/// empty when the plane misses the box or only touches it at a corner or along an edge, otherwise 3 to 6
/// distinct vertices, counter-clockwise seen from +z, with no three collinear (up to a relative 1e-12).
/// Planes through corners, along edges or containing a face are handled (the face itself is returned).
/// Vertices closer than 1e-12 of the box's diagonal are merged. Never throws; non-finite input gives an empty
/// polygon.
std::vector<glm::dvec2> planeBoxPolygon(std::span<const glm::dvec3, 8> viewCorners, double planeZ);

/// Projects a view-space point onto the plane z = planeZ: (x, y) * planeZ / z for a perspective camera
/// (eye at the view-space origin, looking along -z), (x, y) for an orthographic one. For Perspective the
/// caller guarantees planeZ < 0 and p.z < 0 (both in front of the eye); otherwise the result is undefined
/// (not finite for p.z == 0).
inline glm::vec2 projectToPlane(const glm::vec3& p, float planeZ, SlabProjection projection) {
    if (projection == SlabProjection::Orthographic) return {p.x, p.y};
    const float s = planeZ / p.z;
    return {p.x * s, p.y * s};
}

/// Projects every point of `points` (view space) onto the plane z = planeZ as the single-point overload
/// does, writing into `out`. Throws RangeError when out.size() != points.size(), or for Perspective when
/// planeZ is not negative (the plane must lie in front of the eye).
void projectToPlane(std::span<const glm::vec3> points, float planeZ, SlabProjection projection,
                    std::span<glm::vec2> out);

} // namespace slabcast
