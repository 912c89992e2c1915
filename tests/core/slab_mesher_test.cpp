// SPDX-License-Identifier: BSD-3-Clause
// Tests of the slab's bounding polygon (plane_box_polygon) and the per-slab Delaunay mesher (slab_mesher).
#include "data/error.h"
#include "pipeline/plane_box_polygon.h"
#include "pipeline/slab_mesher.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <set>
#include <vector>

namespace slabcast {
namespace {

using test::indexValues;
using test::randomPoints;
using test::unit;

double polygonArea(const std::vector<glm::dvec2>& poly) {
    double a = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const glm::dvec2& p = poly[i];
        const glm::dvec2& q = poly[(i + 1) % poly.size()];
        a += p.x * q.y - p.y * q.x;
    }
    return 0.5 * a;
}

// Strictly convex and counter-clockwise: every turn is a left turn.
bool isStrictlyConvexCcw(const std::vector<glm::dvec2>& poly) {
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const glm::dvec2& a = poly[i];
        const glm::dvec2& b = poly[(i + 1) % poly.size()];
        const glm::dvec2& c = poly[(i + 2) % poly.size()];
        if ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x) <= 0.0) return false;
    }
    return true;
}

// A rotation as three orthonormal rows; view = R * data.
struct Rotation {
    glm::dvec3 u, v, w;
    glm::dvec3 apply(const glm::dvec3& p) const { return {glm::dot(u, p), glm::dot(v, p), glm::dot(w, p)}; }
    glm::dvec3 inverse(const glm::dvec3& p) const { return p.x * u + p.y * v + p.z * w; }
};

std::array<glm::dvec3, 8> transformed(const std::array<glm::dvec3, 8>& corners, const Rotation& r,
                                      const glm::dvec3& shift = {}) {
    std::array<glm::dvec3, 8> out;
    for (int i = 0; i < 8; ++i)
        out[i] = r.apply(corners[i]) + shift;
    return out;
}

// ---------------------------------------------------------------------------------------------------------
// plane_box_polygon

TEST(PlaneBoxPolygon, BoxCornersOrder) {
    const auto c = boxCorners({0, 1, 2}, {3, 4, 5});
    EXPECT_EQ(c[0], glm::dvec3(0, 1, 2));
    EXPECT_EQ(c[1], glm::dvec3(3, 1, 2));
    EXPECT_EQ(c[2], glm::dvec3(0, 4, 2));
    EXPECT_EQ(c[4], glm::dvec3(0, 1, 5));
    EXPECT_EQ(c[7], glm::dvec3(3, 4, 5));
}

TEST(PlaneBoxPolygon, AxisAlignedViewGivesRectangle) {
    const auto corners = boxCorners({0, 0, -3}, {2, 1, -1});
    const auto poly = planeBoxPolygon(corners, -2.0);
    ASSERT_EQ(poly.size(), 4u);
    EXPECT_TRUE(isStrictlyConvexCcw(poly));
    EXPECT_DOUBLE_EQ(polygonArea(poly), 2.0);
    const std::set<std::pair<double, double>> got = [&] {
        std::set<std::pair<double, double>> s;
        for (const auto& p : poly)
            s.insert({p.x, p.y});
        return s;
    }();
    const std::set<std::pair<double, double>> want{{0, 0}, {2, 0}, {2, 1}, {0, 1}};
    EXPECT_EQ(got, want);
}

TEST(PlaneBoxPolygon, PlaneContainingFaceGivesTheFace) {
    const auto corners = boxCorners({0, 0, -3}, {2, 1, -1});
    for (const double z : {-3.0, -1.0}) {
        const auto poly = planeBoxPolygon(corners, z);
        ASSERT_EQ(poly.size(), 4u) << "z = " << z;
        EXPECT_TRUE(isStrictlyConvexCcw(poly));
        EXPECT_DOUBLE_EQ(polygonArea(poly), 2.0);
    }
}

TEST(PlaneBoxPolygon, PlanesMissingTheBoxGiveEmpty) {
    const auto corners = boxCorners({0, 0, -3}, {2, 1, -1});
    EXPECT_TRUE(planeBoxPolygon(corners, -0.5).empty());
    EXPECT_TRUE(planeBoxPolygon(corners, -3.0001).empty());
    EXPECT_TRUE(planeBoxPolygon(corners, std::numeric_limits<double>::quiet_NaN()).empty());
    EXPECT_TRUE(planeBoxPolygon(corners, std::numeric_limits<double>::infinity()).empty());
}

TEST(PlaneBoxPolygon, NonFiniteOrFlatBoxGivesEmpty) {
    auto corners = boxCorners({0, 0, -3}, {2, 1, -1});
    corners[5].x = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(planeBoxPolygon(corners, -2.0).empty());
    const auto point = boxCorners({1, 1, 1}, {1, 1, 1});
    EXPECT_TRUE(planeBoxPolygon(point, 1.0).empty());
}

// The unit cube [-1, 1]^3 with its corner (1, 1, 1) turned towards the viewer (+z).
Rotation cornerTowardsViewer() {
    const glm::dvec3 w = glm::normalize(glm::dvec3(1, 1, 1));
    const glm::dvec3 u = glm::normalize(glm::dvec3(1, -1, 0));
    return {u, glm::cross(w, u), w};
}

TEST(PlaneBoxPolygon, CornerTowardsViewerGivesTriangleNearCorner) {
    const auto corners = transformed(boxCorners({-1, -1, -1}, {1, 1, 1}), cornerTowardsViewer());
    const double top = corners[7].z;
    EXPECT_NEAR(top, std::sqrt(3.0), 1e-12);
    const double depth = 0.3; // below the top corner
    const auto poly = planeBoxPolygon(corners, top - depth);
    ASSERT_EQ(poly.size(), 3u);
    EXPECT_TRUE(isStrictlyConvexCcw(poly));
    // An equilateral triangle centred on the view axis; its vertices lie on the three edges from the top
    // corner at distance depth * sqrt(3) from it.
    const double edge = depth * std::sqrt(3.0);
    for (const auto& p : poly) {
        const glm::dvec3 d = glm::dvec3(p.x, p.y, top - depth) - corners[7];
        EXPECT_NEAR(glm::length(d), edge, 1e-12);
    }
    EXPECT_NEAR(polygonArea(poly), std::sqrt(3.0) / 4.0 * 2.0 * edge * edge, 1e-12);
}

TEST(PlaneBoxPolygon, CornerTowardsViewerGivesRegularHexagonThroughCentre) {
    const auto corners = transformed(boxCorners({-1, -1, -1}, {1, 1, 1}), cornerTowardsViewer());
    const auto poly = planeBoxPolygon(corners, 0.0);
    ASSERT_EQ(poly.size(), 6u);
    EXPECT_TRUE(isStrictlyConvexCcw(poly));
    for (const auto& p : poly)
        EXPECT_NEAR(std::hypot(p.x, p.y), std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(polygonArea(poly), 3.0 * std::sqrt(3.0), 1e-12); // regular hexagon of side sqrt(2)
}

TEST(PlaneBoxPolygon, PlaneThroughCorners) {
    const auto corners = transformed(boxCorners({-1, -1, -1}, {1, 1, 1}), cornerTowardsViewer());
    // Touching only the top corner: no polygon.
    EXPECT_TRUE(planeBoxPolygon(corners, corners[7].z).empty());
    EXPECT_TRUE(planeBoxPolygon(corners, corners[0].z).empty());
    // Through the three neighbours of the top corner (equal z only up to rounding): a triangle with no
    // duplicated vertex.
    const auto poly = planeBoxPolygon(corners, corners[3].z);
    ASSERT_EQ(poly.size(), 3u);
    EXPECT_TRUE(isStrictlyConvexCcw(poly));
    for (const int c : {3, 5, 6}) {
        const bool found = std::any_of(poly.begin(), poly.end(), [&](const glm::dvec2& p) {
            return std::abs(p.x - corners[c].x) < 1e-9 && std::abs(p.y - corners[c].y) < 1e-9;
        });
        EXPECT_TRUE(found) << "corner " << c;
    }
}

TEST(PlaneBoxPolygon, PlaneGrazingACornerOrAnEdgeGivesEmpty) {
    // Edge intersections closer than the merge distance collapse: no sliver polygon, no duplicate vertex.
    const auto cube = transformed(boxCorners({-1, -1, -1}, {1, 1, 1}), cornerTowardsViewer());
    EXPECT_TRUE(planeBoxPolygon(cube, cube[7].z - 1e-14).empty());
    const double s = std::sqrt(0.5);
    const Rotation r{{1, 0, 0}, {0, s, -s}, {0, s, s}};
    const auto tilted = transformed(boxCorners({-1, -1, -1}, {1, 1, 1}), r);
    EXPECT_TRUE(planeBoxPolygon(tilted, tilted[7].z - 1e-14).empty());
    // Slightly further in, a real (small) polygon appears.
    EXPECT_EQ(planeBoxPolygon(cube, cube[7].z - 1e-6).size(), 3u);
    EXPECT_EQ(planeBoxPolygon(tilted, tilted[7].z - 1e-6).size(), 4u);
}

TEST(PlaneBoxPolygon, PlaneAlongEdges) {
    // [-1, 1]^3 turned by 45 degrees about x: two edges at z = 0, one at the top, one at the bottom.
    const double s = std::sqrt(0.5);
    const Rotation r{{1, 0, 0}, {0, s, -s}, {0, s, s}};
    const auto corners = transformed(boxCorners({-1, -1, -1}, {1, 1, 1}), r);
    EXPECT_TRUE(planeBoxPolygon(corners, corners[7].z).empty()); // touches the top edge only
    EXPECT_TRUE(planeBoxPolygon(corners, corners[0].z).empty()); // the bottom edge
    const auto poly = planeBoxPolygon(corners, 0.0);             // through two edges
    ASSERT_EQ(poly.size(), 4u);
    EXPECT_TRUE(isStrictlyConvexCcw(poly));
    EXPECT_NEAR(polygonArea(poly), 2.0 * 2.0 * std::sqrt(2.0), 1e-12);
}

TEST(PlaneBoxPolygon, RandomViewsGiveConvexPolygonsOnTheBox) {
    std::mt19937 rng(20261213);
    const glm::dvec3 lo(-2, 0, 1), hi(3, 1.5, 4);
    const auto box = boxCorners(lo, hi);
    std::size_t counts[7] = {};
    for (int trial = 0; trial < 500; ++trial) {
        glm::dvec3 a(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
        glm::dvec3 b(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
        const glm::dvec3 w = glm::normalize(a);
        const glm::dvec3 u = glm::normalize(glm::cross(w, b));
        const Rotation r{u, glm::cross(w, u), w};
        const glm::dvec3 shift(0.3, -0.2, -10.0);
        const auto corners = transformed(box, r, shift);
        double zMin = corners[0].z, zMax = corners[0].z;
        for (const auto& c : corners)
            zMin = std::min(zMin, c.z), zMax = std::max(zMax, c.z);
        const double z = zMin + (zMax - zMin) * (0.001 + 0.998 * unit(rng));
        const auto poly = planeBoxPolygon(corners, z);
        ASSERT_GE(poly.size(), 3u);
        ASSERT_LE(poly.size(), 6u);
        ++counts[poly.size()];
        EXPECT_TRUE(isStrictlyConvexCcw(poly));
        for (const auto& p : poly) { // back in data space, every vertex lies on the box's surface
            const glm::dvec3 d = r.inverse(glm::dvec3(p.x, p.y, z) - shift);
            const double tol = 1e-9;
            EXPECT_TRUE(d.x > lo.x - tol && d.x < hi.x + tol && d.y > lo.y - tol && d.y < hi.y + tol &&
                        d.z > lo.z - tol && d.z < hi.z + tol);
            const double face = std::min({std::abs(d.x - lo.x), std::abs(d.x - hi.x), std::abs(d.y - lo.y),
                                          std::abs(d.y - hi.y), std::abs(d.z - lo.z), std::abs(d.z - hi.z)});
            EXPECT_LT(face, tol);
        }
    }
    // Random views must reach every polygon size at least once.
    EXPECT_GT(counts[3], 0u);
    EXPECT_GT(counts[4], 0u);
    EXPECT_GT(counts[5], 0u);
    EXPECT_GT(counts[6], 0u);
}

TEST(ProjectToPlane, OrthographicKeepsXY) {
    const glm::vec2 p = projectToPlane(glm::vec3(1.5f, -2.0f, -7.0f), -3.0f, SlabProjection::Orthographic);
    EXPECT_EQ(p, glm::vec2(1.5f, -2.0f));
}

TEST(ProjectToPlane, PerspectiveFollowsViewRays) {
    const glm::vec2 p = projectToPlane(glm::vec3(1.0f, 2.0f, -4.0f), -2.0f, SlabProjection::Perspective);
    EXPECT_FLOAT_EQ(p.x, 0.5f);
    EXPECT_FLOAT_EQ(p.y, 1.0f);
    // Points on one ray through the eye project to the same point; a point on the plane stays put.
    const glm::vec3 dir(0.3f, -0.2f, -1.0f);
    const glm::vec2 a = projectToPlane(dir * 2.0f, -3.0f, SlabProjection::Perspective);
    const glm::vec2 b = projectToPlane(dir * 5.0f, -3.0f, SlabProjection::Perspective);
    EXPECT_NEAR(a.x, b.x, 1e-6f);
    EXPECT_NEAR(a.y, b.y, 1e-6f);
    EXPECT_NEAR(a.x, 0.9f, 1e-6f);
    const glm::vec2 on = projectToPlane(glm::vec3(0.25f, 0.5f, -3.0f), -3.0f, SlabProjection::Perspective);
    EXPECT_EQ(on, glm::vec2(0.25f, 0.5f));
}

TEST(ProjectToPlane, SpanVersionAndRanges) {
    const std::vector<glm::vec3> pts{{1, 2, -4}, {-1, 0, -1}};
    std::vector<glm::vec2> out(2);
    projectToPlane(pts, -2.0f, SlabProjection::Perspective, out);
    EXPECT_EQ(out[0], glm::vec2(0.5f, 1.0f));
    EXPECT_EQ(out[1], glm::vec2(-2.0f, 0.0f));
    projectToPlane(pts, 5.0f, SlabProjection::Orthographic, out);
    EXPECT_EQ(out[1], glm::vec2(-1.0f, 0.0f));
    std::vector<glm::vec2> wrong(1);
    EXPECT_THROW(projectToPlane(pts, -2.0f, SlabProjection::Orthographic, wrong), RangeError);
    EXPECT_THROW(projectToPlane(pts, 0.0f, SlabProjection::Perspective, out), RangeError);
    EXPECT_THROW(projectToPlane(pts, 1.0f, SlabProjection::Perspective, out), RangeError);
}

// ---------------------------------------------------------------------------------------------------------
// slab_mesher

// Brute-force empty circumcircle: no position referenced by the mesh lies strictly inside a triangle's
// circumcircle. The determinant is in long double with a relative tolerance (exact for small integers).
bool bruteForceDelaunay(const SlabMesh& m) {
    std::vector<std::uint32_t> used(m.triangles.begin(), m.triangles.end());
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const glm::vec2 a = m.positions[m.triangles[3 * t]];
        const glm::vec2 b = m.positions[m.triangles[3 * t + 1]];
        const glm::vec2 c = m.positions[m.triangles[3 * t + 2]];
        for (const std::uint32_t i : used) {
            const glm::vec2 d = m.positions[i];
            const long double adx = a.x - d.x, ady = a.y - d.y, bdx = b.x - d.x, bdy = b.y - d.y;
            const long double cdx = c.x - d.x, cdy = c.y - d.y;
            const long double ad = adx * adx + ady * ady, bd = bdx * bdx + bdy * bdy,
                              cd = cdx * cdx + cdy * cdy;
            const long double det =
                adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) + ad * (bdx * cdy - bdy * cdx);
            const long double scale = (ad + bd + cd) * (ad + bd + cd);
            if (det > 1e-12L * scale) return false;
        }
    }
    return true;
}

bool allCcw(const SlabMesh& m) {
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const glm::dvec2 a = m.positions[m.triangles[3 * t]];
        const glm::dvec2 b = m.positions[m.triangles[3 * t + 1]];
        const glm::dvec2 c = m.positions[m.triangles[3 * t + 2]];
        if ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x) <= 0.0) return false;
    }
    return true;
}

std::vector<bool> referenced(const SlabMesh& m) {
    std::vector<bool> r(m.positions.size(), false);
    for (const std::uint32_t i : m.triangles)
        r[i] = true;
    return r;
}

// Number of strict convex hull vertices (collinear boundary points excluded).
std::size_t hullVertexCount(std::vector<glm::vec2> pts) {
    std::sort(pts.begin(), pts.end(), [](auto a, auto b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    const auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<glm::vec2> h(2 * pts.size());
    std::size_t k = 0;
    for (const auto& p : pts) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0)
            --k;
        h[k++] = p;
    }
    for (std::size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
        while (k >= lower && cross(h[k - 2], h[k - 1], pts[i]) <= 0)
            --k;
        h[k++] = pts[i];
    }
    return k - 1;
}

const std::vector<glm::vec2> kSquare{{-0.1f, -0.1f}, {1.1f, -0.1f}, {1.1f, 1.1f}, {-0.1f, 1.1f}};

TEST(SlabMesher, HullModeIsDelaunayOnRandomPoints) {
    for (const std::uint32_t seed : {1u, 2u, 3u}) {
        const std::size_t n = 100 + 200 * (seed - 1); // 100, 300, 500
        const auto pts = randomPoints(n, seed);
        const auto vals = indexValues(n);
        const SlabMesh m = triangulateSlab(pts, vals, kSquare, BoundaryMode::Hull);
        ASSERT_TRUE(m.isValid());
        EXPECT_EQ(m.positions.size(), n); // the polygon is ignored
        EXPECT_EQ(m.dataVertexCount, n);
        EXPECT_EQ(m.duplicatePoints, 0u);
        EXPECT_TRUE(isDelaunay(m));
        EXPECT_TRUE(bruteForceDelaunay(m));
        EXPECT_TRUE(allCcw(m));
        const auto r = referenced(m);
        EXPECT_TRUE(std::all_of(r.begin(), r.end(), [](bool b) { return b; }));
        EXPECT_EQ(m.triangleCount(), 2 * n - 2 - hullVertexCount(pts)) << "seed " << seed;
        EXPECT_EQ(m.values, vals);
    }
}

TEST(SlabMesher, NearestModeGivesPolygonTheNearestValue) {
    const std::size_t n = 400;
    const auto pts = randomPoints(n, 11);
    std::vector<float> vals(n);
    std::mt19937 rng(12);
    for (auto& v : vals)
        v = static_cast<float>(unit(rng));
    const SlabMesh m = triangulateSlab(pts, vals, kSquare, BoundaryMode::Nearest);
    ASSERT_TRUE(m.isValid());
    ASSERT_EQ(m.positions.size(), n + 4);
    EXPECT_TRUE(isDelaunay(m));
    EXPECT_TRUE(bruteForceDelaunay(m));
    EXPECT_TRUE(allCcw(m));
    // The square encloses every point: all n + 4 positions are used and the hull is the square.
    const auto r = referenced(m);
    EXPECT_TRUE(std::all_of(r.begin(), r.end(), [](bool b) { return b; }));
    EXPECT_EQ(m.triangleCount(), 2 * (n + 4) - 2 - 4);
    for (std::size_t j = 0; j < 4; ++j) {
        const glm::vec2 q = kSquare[j];
        std::size_t best = 0;
        for (std::size_t i = 1; i < n; ++i)
            if (glm::length(glm::dvec2(pts[i] - q)) < glm::length(glm::dvec2(pts[best] - q))) best = i;
        EXPECT_EQ(m.values[n + j], vals[best]) << "polygon vertex " << j;
        EXPECT_EQ(m.positions[n + j], q);
    }
    for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(m.values[i], vals[i]);
}

TEST(SlabMesher, TransparentModeGivesNaNAtPolygon) {
    const std::size_t n = 200;
    const auto pts = randomPoints(n, 21);
    const auto vals = indexValues(n);
    const SlabMesh m = triangulateSlab(pts, vals, kSquare, BoundaryMode::Transparent);
    ASSERT_TRUE(m.isValid());
    ASSERT_EQ(m.values.size(), n + 4);
    for (std::size_t j = 0; j < 4; ++j)
        EXPECT_TRUE(std::isnan(m.values[n + j]));
    for (std::size_t i = 0; i < n; ++i)
        EXPECT_FALSE(std::isnan(m.values[i]));
    EXPECT_TRUE(isDelaunay(m));
    EXPECT_EQ(m.triangleCount(), 2 * (n + 4) - 2 - 4);
}

TEST(SlabMesher, HexagonPolygonAndPointsOutsideIt) {
    // A perspective slab can have projected points outside its mid-plane polygon: the mesh covers both.
    std::vector<glm::vec2> hex;
    for (int k = 0; k < 6; ++k)
        hex.emplace_back(0.5f + 0.4f * std::cos(k * 1.0471975512f),
                         0.5f + 0.4f * std::sin(k * 1.0471975512f));
    const auto pts = randomPoints(300, 31);
    const SlabMesh m = triangulateSlab(pts, indexValues(300), hex, BoundaryMode::Nearest);
    ASSERT_TRUE(m.isValid());
    EXPECT_TRUE(isDelaunay(m));
    EXPECT_TRUE(bruteForceDelaunay(m));
    EXPECT_TRUE(allCcw(m));
    const auto r = referenced(m);
    for (std::size_t i = 0; i < 300; ++i)
        EXPECT_TRUE(r[i]);
}

TEST(SlabMesher, EmptySlab) {
    const std::vector<glm::vec2> none;
    const std::vector<float> noValues;
    const SlabMesh hull = triangulateSlab(none, noValues, kSquare, BoundaryMode::Hull);
    EXPECT_TRUE(hull.isValid());
    EXPECT_TRUE(hull.positions.empty());
    EXPECT_TRUE(hull.triangles.empty());
    // With a polygon the slab still covers the domain; without data the nearest value is NaN.
    for (const BoundaryMode mode : {BoundaryMode::Nearest, BoundaryMode::Transparent}) {
        const SlabMesh m = triangulateSlab(none, noValues, kSquare, mode);
        ASSERT_TRUE(m.isValid());
        EXPECT_EQ(m.dataVertexCount, 0u);
        EXPECT_EQ(m.triangleCount(), 2u);
        EXPECT_TRUE(isDelaunay(m));
        EXPECT_TRUE(allCcw(m));
        for (const float v : m.values)
            EXPECT_TRUE(std::isnan(v));
    }
    // No points and no polygon.
    const SlabMesh nothing = triangulateSlab(none, noValues, none, BoundaryMode::Nearest);
    EXPECT_TRUE(nothing.isValid());
    EXPECT_TRUE(nothing.triangles.empty());
    EXPECT_TRUE(isDelaunay(nothing));
}

TEST(SlabMesher, SinglePoint) {
    const std::vector<glm::vec2> one{{0.5f, 0.25f}};
    const std::vector<float> value{7.0f};
    EXPECT_TRUE(triangulateSlab(one, value, kSquare, BoundaryMode::Hull).triangles.empty());
    const SlabMesh m = triangulateSlab(one, value, kSquare, BoundaryMode::Nearest);
    ASSERT_TRUE(m.isValid());
    EXPECT_EQ(m.triangleCount(), 4u);
    EXPECT_TRUE(isDelaunay(m));
    for (std::size_t j = 1; j < 5; ++j)
        EXPECT_EQ(m.values[j], 7.0f);
}

TEST(SlabMesher, TwoPoints) {
    const std::vector<glm::vec2> two{{0.2f, 0.2f}, {0.8f, 0.6f}};
    const std::vector<float> vals{1.0f, 2.0f};
    const SlabMesh hull = triangulateSlab(two, vals, kSquare, BoundaryMode::Hull);
    EXPECT_TRUE(hull.isValid());
    EXPECT_TRUE(hull.triangles.empty());
    const SlabMesh m = triangulateSlab(two, vals, kSquare, BoundaryMode::Nearest);
    ASSERT_TRUE(m.isValid());
    EXPECT_EQ(m.triangleCount(), 2u * 6u - 2u - 4u);
    EXPECT_TRUE(isDelaunay(m));
    EXPECT_EQ(m.values[2], 1.0f); // (-0.1, -0.1) is nearest to (0.2, 0.2)
    EXPECT_EQ(m.values[4], 2.0f); // (1.1, 1.1) is nearest to (0.8, 0.6)
}

TEST(SlabMesher, CollinearPoints) {
    std::vector<glm::vec2> line;
    for (int i = 0; i < 20; ++i)
        line.emplace_back(0.05f * static_cast<float>(i), 0.025f * static_cast<float>(i));
    const auto vals = indexValues(line.size());
    const SlabMesh hull = triangulateSlab(line, vals, kSquare, BoundaryMode::Hull);
    EXPECT_TRUE(hull.isValid());
    EXPECT_TRUE(hull.triangles.empty());
    const SlabMesh m = triangulateSlab(line, vals, kSquare, BoundaryMode::Transparent);
    ASSERT_TRUE(m.isValid());
    EXPECT_TRUE(isDelaunay(m));
    EXPECT_TRUE(bruteForceDelaunay(m));
    EXPECT_TRUE(allCcw(m));
    const auto r = referenced(m);
    EXPECT_TRUE(std::all_of(r.begin(), r.end(), [](bool b) { return b; }));
    EXPECT_EQ(m.triangleCount(), 2 * (line.size() + 4) - 2 - 4);
}

TEST(SlabMesher, DuplicatePoints) {
    auto pts = randomPoints(100, 41);
    std::vector<float> vals = indexValues(100);
    // Points 100..149 repeat points 0..49 exactly, with other values.
    for (std::size_t i = 0; i < 50; ++i) {
        pts.push_back(pts[i]);
        vals.push_back(1000.0f + static_cast<float>(i));
    }
    const SlabMesh m = triangulateSlab(pts, vals, {}, BoundaryMode::Hull);
    ASSERT_TRUE(m.isValid());
    EXPECT_EQ(m.duplicatePoints, 50u);
    EXPECT_EQ(m.positions.size(), 150u);
    EXPECT_TRUE(isDelaunay(m));
    EXPECT_TRUE(bruteForceDelaunay(m));
    const auto r = referenced(m);
    for (std::size_t i = 0; i < 100; ++i)
        EXPECT_TRUE(r[i]) << i; // the lowest index is the one used
    for (std::size_t i = 100; i < 150; ++i)
        EXPECT_FALSE(r[i]) << i;
    EXPECT_EQ(m.triangleCount(),
              2 * 100 - 2 - hullVertexCount(std::vector<glm::vec2>(pts.begin(), pts.begin() + 100)));
}

TEST(SlabMesher, AllDuplicates) {
    const std::vector<glm::vec2> same(10, glm::vec2(0.5f, 0.5f));
    const auto vals = indexValues(10);
    const SlabMesh hull = triangulateSlab(same, vals, kSquare, BoundaryMode::Hull);
    EXPECT_TRUE(hull.isValid());
    EXPECT_TRUE(hull.triangles.empty());
    EXPECT_EQ(hull.duplicatePoints, 9u);
    const SlabMesh m = triangulateSlab(same, vals, kSquare, BoundaryMode::Nearest);
    ASSERT_TRUE(m.isValid());
    EXPECT_EQ(m.triangleCount(), 4u);
    EXPECT_TRUE(isDelaunay(m));
    const auto r = referenced(m);
    EXPECT_TRUE(r[0]);
    for (std::size_t i = 1; i < 10; ++i)
        EXPECT_FALSE(r[i]);
    for (std::size_t j = 10; j < 14; ++j)
        EXPECT_EQ(m.values[j], 0.0f); // value of the kept point 0
}

TEST(SlabMesher, PolygonVertexOnADataPoint) {
    std::vector<glm::vec2> pts = randomPoints(50, 51);
    pts.push_back(kSquare[2]); // a data point exactly on a polygon vertex
    const auto vals = indexValues(pts.size());
    const SlabMesh m = triangulateSlab(pts, vals, kSquare, BoundaryMode::Transparent);
    ASSERT_TRUE(m.isValid());
    EXPECT_TRUE(isDelaunay(m));
    const auto r = referenced(m);
    EXPECT_TRUE(r[50]);      // the data point is kept ...
    EXPECT_FALSE(r[51 + 2]); // ... and the coinciding polygon vertex is not referenced
    EXPECT_EQ(m.triangleCount(), 2 * 54u - 2 - 4);
}

TEST(SlabMesher, CocircularGridPoints) {
    std::vector<glm::vec2> grid;
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 10; ++x)
            grid.emplace_back(static_cast<float>(x), static_cast<float>(y));
    const auto vals = indexValues(grid.size());
    const SlabMesh m = triangulateSlab(grid, vals, {}, BoundaryMode::Hull);
    ASSERT_TRUE(m.isValid());
    EXPECT_TRUE(isDelaunay(m));
    EXPECT_TRUE(bruteForceDelaunay(m));
    EXPECT_TRUE(allCcw(m));
    EXPECT_EQ(m.triangleCount(), 2u * 9u * 9u); // 2n - 2 - 36 boundary points
    const auto r = referenced(m);
    EXPECT_TRUE(std::all_of(r.begin(), r.end(), [](bool b) { return b; }));
}

TEST(SlabMesher, NaNCoordinatesAreSkipped) {
    auto pts = randomPoints(60, 61);
    auto vals = indexValues(60);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    pts[5].x = nan;
    pts[17].y = std::numeric_limits<float>::infinity();
    vals[20] = nan; // a NaN value is data, kept as is
    std::vector<glm::vec2> poly = kSquare;
    poly.push_back({nan, 0.0f});
    const SlabMesh m = triangulateSlab(pts, vals, poly, BoundaryMode::Nearest);
    ASSERT_TRUE(m.isValid());
    EXPECT_EQ(m.skippedPoints, 3u);
    EXPECT_TRUE(isDelaunay(m));
    const auto r = referenced(m);
    EXPECT_FALSE(r[5]);
    EXPECT_FALSE(r[17]);
    EXPECT_TRUE(r[20]);
    EXPECT_FALSE(r[64]);
    EXPECT_TRUE(std::isnan(m.values[20]));
    EXPECT_TRUE(std::isnan(m.values[64]));
}

TEST(SlabMesher, MismatchedValuesThrow) {
    const auto pts = randomPoints(10, 71);
    const std::vector<float> vals(9, 0.0f);
    SlabMesh out;
    EXPECT_THROW(triangulateSlab(pts, vals, kSquare, BoundaryMode::Nearest, out), RangeError);
    EXPECT_TRUE(out.isValid());
    EXPECT_TRUE(out.positions.empty());
}

TEST(SlabMesher, IsDelaunayRejectsBadMeshes) {
    // A convex quadrilateral split along the wrong diagonal is not Delaunay.
    SlabMesh m;
    m.positions = {{0, 0}, {4, 0}, {4, 1}, {0, 1}};
    m.values.assign(4, 0.0f);
    m.dataVertexCount = 4;
    m.triangles = {0, 1, 3, 1, 2, 3}; // the diagonal 1-3: the long one of a flat rectangle ... both equal
    EXPECT_TRUE(isDelaunay(m));       // a rectangle is cocircular: either diagonal is Delaunay
    m.positions = {{0, 0}, {4, 0}, {4.5f, 1}, {0, 1}};
    m.triangles = {0, 1, 3, 1, 2, 3};
    const bool first = isDelaunay(m);
    m.triangles = {0, 1, 2, 0, 2, 3};
    const bool second = isDelaunay(m);
    EXPECT_NE(first, second); // exactly one diagonal of a non-cocircular quadrilateral is Delaunay
    m.triangles = {0, 3, 1};  // clockwise
    EXPECT_FALSE(isDelaunay(m));
    m.triangles = {0, 1, 7}; // out of range
    EXPECT_FALSE(m.isValid());
    EXPECT_FALSE(isDelaunay(m));
}

TEST(SlabMesher, BufferReuseKeepsCapacity) {
    SlabMesh out;
    const auto big = randomPoints(2000, 81);
    triangulateSlab(big, indexValues(big.size()), kSquare, BoundaryMode::Nearest, out);
    ASSERT_TRUE(isDelaunay(out));
    const std::size_t capPos = out.positions.capacity(), capVal = out.values.capacity();
    const std::size_t capTri = out.triangles.capacity();
    const auto* triData = out.triangles.data();
    const auto small = randomPoints(500, 82);
    triangulateSlab(small, indexValues(small.size()), kSquare, BoundaryMode::Nearest, out);
    EXPECT_EQ(out.positions.size(), 504u);
    EXPECT_EQ(out.positions.capacity(), capPos);
    EXPECT_EQ(out.values.capacity(), capVal);
    EXPECT_EQ(out.triangles.capacity(), capTri);
    EXPECT_EQ(out.triangles.data(), triData);
    EXPECT_TRUE(isDelaunay(out));
    // The result equals a fresh call.
    const SlabMesh fresh = triangulateSlab(small, indexValues(small.size()), kSquare, BoundaryMode::Nearest);
    EXPECT_EQ(out.triangles, fresh.triangles);
    EXPECT_EQ(out.positions, fresh.positions);
}

TEST(SlabMesher, LargeSlabAgainstRawCgal) {
    // Timing is printed, not asserted; the face counts must agree.
    const std::size_t n = 100000;
    const auto pts = randomPoints(n, 91);
    const auto vals = indexValues(n);
    using Clock = std::chrono::steady_clock;
    SlabMesh out;
    triangulateSlab(pts, vals, kSquare, BoundaryMode::Hull, out); // warm the buffers
    const auto t0 = Clock::now();
    triangulateSlab(pts, vals, kSquare, BoundaryMode::Hull, out);
    const auto t1 = Clock::now();
    const std::size_t rawFaces = rawDelaunayFaceCount(pts);
    const auto t2 = Clock::now();
    const double wrapped = std::chrono::duration<double>(t1 - t0).count();
    const double raw = std::chrono::duration<double>(t2 - t1).count();
    std::printf(
        "[ timing ] %zu random points: triangulateSlab %.3f s, raw CGAL insertion %.3f s, ratio %.2f\n", n,
        wrapped, raw, raw / wrapped);
    EXPECT_EQ(out.triangleCount(), rawFaces);
    EXPECT_EQ(out.triangleCount(), 2 * n - 2 - hullVertexCount(pts));
    EXPECT_TRUE(isDelaunay(out));
}

} // namespace
} // namespace slabcast
