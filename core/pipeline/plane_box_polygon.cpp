// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/plane_box_polygon.h"

#include "data/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace slabcast {

namespace {

// The 12 edges of the box as pairs of corner indices differing in exactly one bit.
constexpr std::array<std::array<int, 2>, 12> kEdges{{
    {0, 1},
    {2, 3},
    {4, 5},
    {6, 7}, // along x
    {0, 2},
    {1, 3},
    {4, 6},
    {5, 7}, // along y
    {0, 4},
    {1, 5},
    {2, 6},
    {3, 7}, // along z
}};

double cross(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Relative tolerance on the sine of a turn's angle: turns flatter than this count as straight.
constexpr double kStraightSine = 1e-12;

// True when o -> a -> b does not turn left by more than rounding (|sin| <= kStraightSine), judged relative
// to the lengths involved so that a small but real polygon is kept.
bool notLeftTurn(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    const double la = std::hypot(a.x - o.x, a.y - o.y);
    const double lb = std::hypot(b.x - o.x, b.y - o.y);
    return cross(o, a, b) <= kStraightSine * la * lb;
}

// Andrew's monotone chain on at most 12 points. Points within `mergeDistance` of each other are merged
// first and flat turns dropped, so a plane through a corner or an edge (where several edge intersections
// coincide up to rounding) yields distinct, strictly convex vertices.
std::vector<glm::dvec2> convexHull(std::vector<glm::dvec2> pts, double mergeDistance) {
    std::sort(pts.begin(), pts.end(), [](const glm::dvec2& a, const glm::dvec2& b) {
        return a.x < b.x || (a.x == b.x && a.y < b.y);
    });
    std::vector<glm::dvec2> unique;
    for (const glm::dvec2& p : pts) {
        const bool near = std::any_of(unique.begin(), unique.end(), [&](const glm::dvec2& q) {
            return std::abs(p.x - q.x) <= mergeDistance && std::abs(p.y - q.y) <= mergeDistance;
        });
        if (!near) unique.push_back(p);
    }
    if (unique.size() < 3) return {};
    std::vector<glm::dvec2> hull(2 * unique.size());
    std::size_t k = 0;
    for (const glm::dvec2& p : unique) { // lower chain
        while (k >= 2 && notLeftTurn(hull[k - 2], hull[k - 1], p))
            --k;
        hull[k++] = p;
    }
    for (std::size_t i = unique.size() - 1, lower = k + 1; i-- > 0;) { // upper chain
        const glm::dvec2& p = unique[i];
        while (k >= lower && notLeftTurn(hull[k - 2], hull[k - 1], p))
            --k;
        hull[k++] = p;
    }
    hull.resize(k - 1); // the last point repeats the first
    if (hull.size() < 3) return {};
    return hull;
}

} // namespace

std::array<glm::dvec3, 8> boxCorners(const glm::dvec3& lo, const glm::dvec3& hi) {
    std::array<glm::dvec3, 8> corners;
    for (int i = 0; i < 8; ++i)
        corners[i] = {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
    return corners;
}

std::vector<glm::dvec2> planeBoxPolygon(std::span<const glm::dvec3, 8> viewCorners, double planeZ) {
    if (!std::isfinite(planeZ)) return {};
    double diagonal = 0.0;
    for (const glm::dvec3& c : viewCorners) {
        if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z)) return {};
        const glm::dvec3 d = c - viewCorners[0];
        diagonal = std::max(diagonal, std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
    }
    if (diagonal == 0.0) return {};

    std::vector<glm::dvec2> pts;
    pts.reserve(12);
    for (const glm::dvec3& c : viewCorners)
        if (c.z == planeZ) pts.emplace_back(c.x, c.y);
    for (const auto& [ia, ib] : kEdges) {
        const glm::dvec3& a = viewCorners[ia];
        const glm::dvec3& b = viewCorners[ib];
        const double da = a.z - planeZ;
        const double db = b.z - planeZ;
        // Strict sign change only: endpoints on the plane were added above.
        if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
            const double t = da / (da - db);
            pts.emplace_back(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        }
    }
    return convexHull(std::move(pts), 1e-12 * diagonal);
}

void projectToPlane(std::span<const glm::vec3> points, float planeZ, SlabProjection projection,
                    std::span<glm::vec2> out) {
    if (out.size() != points.size())
        throw RangeError("projectToPlane: output size " + std::to_string(out.size()) +
                         " differs from the point count " + std::to_string(points.size()));
    if (projection == SlabProjection::Perspective && !(planeZ < 0.0f))
        throw RangeError("projectToPlane: perspective plane z = " + std::to_string(planeZ) +
                         " outside (-inf, 0): it must lie in front of the eye");
    for (std::size_t i = 0; i < points.size(); ++i)
        out[i] = projectToPlane(points[i], planeZ, projection);
}

} // namespace slabcast
