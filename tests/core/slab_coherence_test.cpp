// SPDX-License-Identifier: BSD-3-Clause
// Tests of the temporal-coherence paths of the slab mesher (issue 9): repairing a moved slab's previous mesh
// by edge flips (repairSlabMesh) and inserting in an earlier frame's spatial order (triangulateSlabInOrder).
#include "data/error.h"
#include "pipeline/slab_mesher.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stop_token>
#include <vector>

namespace slabcast {
namespace {

using test::indexValues;
using test::randomPoints;
using test::unit;

// Triangles as sorted canonical triples (smallest index first, orientation kept).
std::vector<std::array<std::uint32_t, 3>> canonical(const SlabMesh& m) {
    std::vector<std::array<std::uint32_t, 3>> t(m.triangleCount());
    for (std::size_t i = 0; i < t.size(); ++i) {
        const std::uint32_t* v = &m.triangles[3 * i];
        const int k = v[0] < v[1] ? (v[0] < v[2] ? 0 : 2) : (v[1] < v[2] ? 1 : 2);
        t[i] = {v[k], v[(k + 1) % 3], v[(k + 2) % 3]};
    }
    std::sort(t.begin(), t.end());
    return t;
}

SlabMesh full(const std::vector<glm::vec2>& pts, BoundaryMode mode = BoundaryMode::Hull,
              const std::vector<glm::vec2>& polygon = {}) {
    return triangulateSlab(pts, indexValues(pts.size()), polygon, mode);
}

// A thin 3D slab (z in [0, 0.05]) seen after a rotation by `degrees` about the y axis, orthographically:
// what a kept slab looks like during a drag.
std::vector<glm::vec2> rotatedSlab(std::size_t n, std::uint32_t seed, double degrees) {
    std::mt19937 rng(seed);
    const double a = degrees * 3.14159265358979323846 / 180.0;
    std::vector<glm::vec2> pts(n);
    for (auto& p : pts) {
        const double x = unit(rng), y = unit(rng), z = 0.05 * unit(rng);
        p = {static_cast<float>(x * std::cos(a) + z * std::sin(a)), static_cast<float>(y)};
    }
    return pts;
}

TEST(SlabRepair, FlipsGiveExactlyTheDelaunayTriangulationDuringADrag) {
    const std::size_t n = 3000;
    SlabMesh mesh = full(rotatedSlab(n, 7, 0.0));
    std::size_t flips = 0;
    for (int frame = 1; frame <= 10; ++frame) {
        const std::vector<glm::vec2> pts = rotatedSlab(n, 7, 0.5 * frame);
        SlabRepairStats st;
        ASSERT_TRUE(repairSlabMesh(pts, indexValues(n), {}, BoundaryMode::Hull, mesh, &st));
        EXPECT_TRUE(mesh.isValid());
        EXPECT_TRUE(isDelaunay(mesh));
        const SlabMesh reference = full(pts);
        EXPECT_EQ(canonical(mesh), canonical(reference)) << "frame " << frame; // random points: no ties
        EXPECT_EQ(mesh.positions, pts);
        EXPECT_EQ(mesh.values, indexValues(n));
        if (st.outcome == SlabRepair::Flipped) flips += st.flips;
        else EXPECT_EQ(st.outcome, SlabRepair::FallbackInverted);
    }
    EXPECT_GT(flips, 0u);
}

TEST(SlabRepair, HullVertexThatBecomesReflexIsCovered) {
    // a and b on the bottom row, p just below the segment ab: a hull vertex. Moved just above it, p is
    // inside the hull of the others; its triangles keep their orientation.
    std::vector<glm::vec2> pts = randomPoints(200, 3);
    for (auto& q : pts)
        q.y = 0.1f + 0.9f * q.y;
    pts.push_back({0.2f, 0.0f});
    pts.push_back({0.8f, 0.0f});
    pts.push_back({0.5f, -0.001f});
    SlabMesh mesh = full(pts);
    pts.back().y = 0.001f;
    SlabRepairStats st;
    ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::Flipped);
    EXPECT_GE(st.hullTriangles, 1u);
    EXPECT_TRUE(isDelaunay(mesh));
    EXPECT_EQ(canonical(mesh), canonical(full(pts)));
}

TEST(SlabRepair, FewInvertedTrianglesAreRepairedLocally) {
    std::vector<glm::vec2> pts = randomPoints(500, 11);
    SlabMesh mesh = full(pts);
    std::swap(pts[0], pts[1]); // two points exchange places: their triangles invert
    SlabRepairStats st;
    ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::Flipped);
    EXPECT_GT(st.invertedTriangles, 0u);
    EXPECT_GE(st.reinserted, 1u);
    EXPECT_TRUE(isDelaunay(mesh));
    EXPECT_EQ(canonical(mesh), canonical(full(pts)));
}

TEST(SlabRepair, ManyInvertedTrianglesFallBack) {
    std::vector<glm::vec2> pts = randomPoints(500, 13);
    SlabMesh mesh = full(pts);
    for (auto& p : pts)
        p.x = -p.x; // a mirror image: every triangle inverts
    SlabRepairStats st;
    ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::FallbackInverted);
    EXPECT_EQ(st.invertedTriangles, full(randomPoints(500, 13)).triangleCount());
    EXPECT_EQ(st.flips, 0u);
    EXPECT_TRUE(isDelaunay(mesh));
    EXPECT_EQ(canonical(mesh), canonical(full(pts)));
}

TEST(SlabRepair, RandomMotionsAlwaysGiveTheDelaunayTriangulation) {
    std::mt19937 rng(5);
    std::size_t flipped = 0, fallbacks = 0, hullTriangles = 0, reinserted = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const std::size_t n = 4 + rng() % 60;
        std::vector<glm::vec2> pts = randomPoints(n, 100 + trial);
        SlabMesh mesh = full(pts);
        const double scale = std::pow(10.0, -4.0 + 3.0 * unit(rng)); // 1e-4 to 1e-1
        for (auto& p : pts)
            p += glm::vec2(static_cast<float>(scale * (unit(rng) - 0.5)), static_cast<float>(scale * (unit(rng) - 0.5)));
        SlabRepairStats st;
        ASSERT_TRUE(repairSlabMesh(pts, indexValues(n), {}, BoundaryMode::Hull, mesh, &st));
        ASSERT_TRUE(isDelaunay(mesh)) << "trial " << trial;
        ASSERT_EQ(canonical(mesh), canonical(full(pts))) << "trial " << trial;
        (st.outcome == SlabRepair::Flipped ? flipped : fallbacks) += 1;
        hullTriangles += st.hullTriangles;
        reinserted += st.reinserted;
    }
    EXPECT_GT(flipped, 50u); // both paths are exercised
    EXPECT_GT(fallbacks, 10u);
    EXPECT_GT(hullTriangles, 0u);
    EXPECT_GT(reinserted, 0u);
}

TEST(SlabRepair, CocircularGridStaysDelaunay) {
    std::vector<glm::vec2> grid;
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j)
            grid.push_back({static_cast<float>(i), static_cast<float>(j)});
    SlabMesh mesh = full(grid);
    for (const float shear : {0.0f, 1e-3f, 2e-3f}) {
        std::vector<glm::vec2> pts = grid;
        for (auto& p : pts)
            p.x += shear * p.y;
        SlabRepairStats st;
        ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), {}, BoundaryMode::Hull, mesh, &st));
        // The rounded shear bends the collinear right column: slivers are glued onto it, and the next shear
        // may invert one of them (a fallback).
        if (shear == 0.0f) {
            EXPECT_EQ(st.outcome, SlabRepair::Flipped);
        }
        EXPECT_TRUE(isDelaunay(mesh));
        EXPECT_EQ(mesh.triangleCount(), full(pts).triangleCount()); // ties may pick other diagonals
    }
}

TEST(SlabRepair, DuplicatesInThePreviousMeshFallBack) {
    std::vector<glm::vec2> pts = randomPoints(100, 2);
    pts.push_back(pts[10]);
    SlabMesh mesh = full(pts);
    ASSERT_EQ(mesh.duplicatePoints, 1u);
    pts.back().x += 1e-3f; // the duplicate separates: it must be inserted
    SlabRepairStats st;
    ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::FallbackUnsupported);
    EXPECT_EQ(mesh.duplicatePoints, 0u);
    EXPECT_EQ(canonical(mesh), canonical(full(pts)));
}

TEST(SlabRepair, DuplicatesThatStayDuplicatesAreRepaired) {
    // Coincident data points project to one place in every view.
    std::vector<glm::vec2> pts = randomPoints(300, 21);
    pts.push_back(pts[10]);
    pts.push_back(pts[10]);
    pts.insert(pts.begin(), pts[50]); // a duplicate before its original: index 0 is the referenced one
    SlabMesh mesh = full(pts);
    ASSERT_EQ(mesh.duplicatePoints, 3u);
    for (auto& p : pts)
        p = {p.x * 1.0001f + 1e-5f * p.y, p.y};
    SlabRepairStats st;
    ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::Flipped);
    EXPECT_EQ(mesh.duplicatePoints, 3u);
    EXPECT_TRUE(isDelaunay(mesh));
    EXPECT_EQ(canonical(mesh), canonical(full(pts)));
}

TEST(SlabRepair, PointsThatNowCoincideFallBack) {
    std::vector<glm::vec2> pts = randomPoints(100, 4);
    SlabMesh mesh = full(pts);
    pts[20] = pts[21];
    SlabRepairStats st;
    ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_NE(st.outcome, SlabRepair::Flipped);
    EXPECT_EQ(mesh.duplicatePoints, 1u);
    EXPECT_TRUE(isDelaunay(mesh));
}

TEST(SlabRepair, CollinearEmptyAndNaN) {
    // Collinear before: no triangles to repair; after: a triangle.
    std::vector<glm::vec2> line{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
    SlabMesh mesh = full(line);
    ASSERT_EQ(mesh.triangleCount(), 0u);
    std::vector<glm::vec2> bent = line;
    bent[1].y = 0.5f;
    SlabRepairStats st;
    ASSERT_TRUE(repairSlabMesh(bent, indexValues(4), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::FallbackUnsupported);
    EXPECT_EQ(canonical(mesh), canonical(full(bent)));
    // Becoming collinear: every triangle flattens.
    ASSERT_TRUE(repairSlabMesh(line, indexValues(4), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::FallbackInverted);
    EXPECT_EQ(mesh.triangleCount(), 0u);
    EXPECT_TRUE(mesh.isValid());
    // Empty.
    ASSERT_TRUE(repairSlabMesh({}, {}, {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_TRUE(mesh.positions.empty());
    EXPECT_TRUE(mesh.triangles.empty());
    // A NaN point: skipped and counted, as triangulateSlab does.
    std::vector<glm::vec2> pts = randomPoints(50, 9);
    mesh = full(pts);
    pts[3].x = std::numeric_limits<float>::quiet_NaN();
    ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::FallbackUnsupported);
    EXPECT_EQ(mesh.skippedPoints, 1u);
    EXPECT_TRUE(isDelaunay(mesh));
}

TEST(SlabRepair, OtherBoundaryModesAndCountsFallBack) {
    const std::vector<glm::vec2> pts = randomPoints(80, 12);
    const std::vector<glm::vec2> square{{-1, -1}, {2, -1}, {2, 2}, {-1, 2}};
    SlabMesh mesh = full(pts, BoundaryMode::Nearest, square);
    SlabRepairStats st;
    ASSERT_TRUE(repairSlabMesh(pts, indexValues(pts.size()), square, BoundaryMode::Nearest, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::FallbackUnsupported);
    const SlabMesh reference = full(pts, BoundaryMode::Nearest, square);
    EXPECT_EQ(canonical(mesh), canonical(reference));
    EXPECT_EQ(mesh.values, reference.values);
    // A different point count than the previous mesh's.
    const std::vector<glm::vec2> fewer(pts.begin(), pts.begin() + 60);
    mesh = full(pts);
    ASSERT_TRUE(repairSlabMesh(fewer, indexValues(60), {}, BoundaryMode::Hull, mesh, &st));
    EXPECT_EQ(st.outcome, SlabRepair::FallbackUnsupported);
    EXPECT_EQ(canonical(mesh), canonical(full(fewer)));
    EXPECT_THROW(repairSlabMesh(pts, indexValues(3), {}, BoundaryMode::Hull, mesh, &st), RangeError);
}

TEST(SlabRepair, StopRequestedClearsTheMesh) {
    const std::size_t n = 20000;
    SlabMesh mesh = full(rotatedSlab(n, 1, 0.0));
    std::stop_source source;
    source.request_stop();
    SlabRepairStats st;
    EXPECT_FALSE(repairSlabMesh(rotatedSlab(n, 1, 0.5), indexValues(n), {}, BoundaryMode::Hull, mesh, &st,
                                source.get_token()));
    EXPECT_EQ(st.outcome, SlabRepair::Stopped);
    EXPECT_TRUE(mesh.positions.empty());
    EXPECT_TRUE(mesh.triangles.empty());
}

TEST(SlabInOrder, PreviousSpatialOrderGivesTheSameTriangulation) {
    const std::size_t n = 5000;
    const std::vector<std::uint32_t> order = spatialOrder(rotatedSlab(n, 8, 0.0));
    ASSERT_EQ(order.size(), n);
    const std::vector<glm::vec2> pts = rotatedSlab(n, 8, 3.0);
    SlabMesh mesh;
    ASSERT_TRUE(triangulateSlabInOrder(pts, indexValues(n), {}, BoundaryMode::Hull, order, mesh));
    EXPECT_TRUE(isDelaunay(mesh));
    EXPECT_EQ(canonical(mesh), canonical(full(pts)));
    // Any order, or none at all (the missing points follow in index order), gives the same.
    const std::vector<std::uint32_t> half(order.begin(), order.begin() + n / 2);
    ASSERT_TRUE(triangulateSlabInOrder(pts, indexValues(n), {}, BoundaryMode::Hull, half, mesh));
    EXPECT_EQ(canonical(mesh), canonical(full(pts)));
    ASSERT_TRUE(triangulateSlabInOrder(pts, indexValues(n), {}, BoundaryMode::Hull, {}, mesh));
    EXPECT_EQ(canonical(mesh), canonical(full(pts)));
}

TEST(SlabInOrder, DuplicatesNaNAndPolygonAsTriangulateSlab) {
    std::vector<glm::vec2> pts = randomPoints(300, 6);
    pts.push_back(pts[5]);
    pts.push_back(pts[7]);
    pts[9].y = std::numeric_limits<float>::quiet_NaN();
    const std::vector<glm::vec2> square{{-1, -1}, {2, -1}, {2, 2}, {-1, 2}};
    std::vector<std::uint32_t> order = spatialOrder(pts);
    EXPECT_EQ(order.size(), pts.size() - 1); // the NaN point is left out
    std::reverse(order.begin(), order.end()); // the duplicates now come before their originals
    for (const BoundaryMode mode : {BoundaryMode::Hull, BoundaryMode::Nearest, BoundaryMode::Transparent}) {
        SlabMesh mesh;
        ASSERT_TRUE(triangulateSlabInOrder(pts, indexValues(pts.size()), square, mode, order, mesh));
        const SlabMesh reference = full(pts, mode, square);
        EXPECT_EQ(canonical(mesh), canonical(reference)); // the lowest index of equal points is referenced
        EXPECT_EQ(mesh.duplicatePoints, 2u);
        EXPECT_EQ(mesh.skippedPoints, 1u);
        EXPECT_EQ(mesh.polygonNearest, reference.polygonNearest);
        EXPECT_TRUE(isDelaunay(mesh));
    }
}

TEST(SlabInOrder, CollinearAndEmpty) {
    const std::vector<glm::vec2> line{{0, 0}, {1, 1}, {2, 2}};
    SlabMesh mesh;
    ASSERT_TRUE(triangulateSlabInOrder(line, indexValues(3), {}, BoundaryMode::Hull, spatialOrder(line), mesh));
    EXPECT_EQ(mesh.triangleCount(), 0u);
    EXPECT_TRUE(mesh.isValid());
    ASSERT_TRUE(triangulateSlabInOrder({}, {}, {}, BoundaryMode::Hull, {}, mesh));
    EXPECT_TRUE(mesh.positions.empty());
    EXPECT_TRUE(spatialOrder({}).empty());
}

TEST(SlabInOrder, BadOrdersThrow) {
    const std::vector<glm::vec2> pts = randomPoints(10, 1);
    SlabMesh mesh;
    const std::vector<std::uint32_t> repeated{0, 1, 1}, outside{0, 10};
    EXPECT_THROW(triangulateSlabInOrder(pts, indexValues(10), {}, BoundaryMode::Hull, repeated, mesh), RangeError);
    EXPECT_THROW(triangulateSlabInOrder(pts, indexValues(10), {}, BoundaryMode::Hull, outside, mesh), RangeError);
    EXPECT_THROW(triangulateSlabInOrder(pts, indexValues(9), {}, BoundaryMode::Hull, {}, mesh), RangeError);
    EXPECT_TRUE(mesh.positions.empty());
}

} // namespace
} // namespace slabcast
