// SPDX-License-Identifier: BSD-3-Clause
// Tests of the 3D Delaunay wrapper (hierarchy/delaunay_3d) and of the demo scenes (demo/demo_scenes).
#include "test_support.h"

#include "data/boundary_surface.h"
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "hierarchy/delaunay_3d.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <tuple>

namespace slabcast {
namespace {

using Tet = std::array<std::uint32_t, 4>;

// Uniform in [0, 1) from one raw draw (24 bits: exact in float).
float unit(std::mt19937& rng) { return static_cast<float>(rng() >> 8) * (1.0f / 16777216.0f); }

std::vector<glm::vec3> randomPoints(std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<glm::vec3> p(n);
    for (glm::vec3& v : p) v = {unit(rng), unit(rng), unit(rng)};
    return p;
}

std::vector<glm::vec3> cubeCorners() {
    std::vector<glm::vec3> p;
    for (int i = 0; i < 8; ++i) p.emplace_back(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1));
    return p;
}

// Six times the signed volume, in double: the float inputs convert exactly, so only the final products
// round.
double orient(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d) {
    const glm::dvec3 u = glm::dvec3(b) - glm::dvec3(a), v = glm::dvec3(c) - glm::dvec3(a),
                     w = glm::dvec3(d) - glm::dvec3(a);
    return u.x * (v.y * w.z - v.z * w.y) - u.y * (v.x * w.z - v.z * w.x) + u.z * (v.x * w.y - v.y * w.x);
}

double totalVolume(std::span<const glm::vec3> p, std::span<const Tet> cells) {
    double sum = 0;
    for (const Tet& c : cells) sum += orient(p[c[0]], p[c[1]], p[c[2]], p[c[3]]) / 6.0;
    return sum;
}

// Checks that the cells tile the convex hull of the points they use: every cell is positively oriented;
// every triangle is shared by at most two cells, with opposite orientations; the triangles used once (the
// boundary) have every point on their inner side (so the boundary is convex and holds all the points);
// and V - E + F - T = 1 (a ball). Returns the number of boundary triangles.
std::size_t expectTilesConvexHull(std::span<const glm::vec3> p, std::span<const Tet> cells, std::size_t vertices) {
    // The outward faces of a positively oriented tet (0,1,2,3): each has the opposite corner on its negative
    // side, as orient(1,2,3,0) = -orient(0,1,2,3).
    static constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    struct FaceUse {
        int count = 0, orientationSum = 0; // orientation: +1 / -1 relative to the sorted corners
        std::array<std::uint32_t, 3> outward{};
    };
    std::map<std::array<std::uint32_t, 3>, FaceUse> faces;
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (const Tet& c : cells) {
        EXPECT_GT(orient(p[c[0]], p[c[1]], p[c[2]], p[c[3]]), 0.0);
        for (const auto& f : kFaces) {
            const std::array<std::uint32_t, 3> oriented = {c[f[0]], c[f[1]], c[f[2]]};
            std::array<std::uint32_t, 3> key = oriented;
            // Sorting three items: count the swaps for the permutation's parity.
            int sign = 1;
            if (key[0] > key[1]) std::swap(key[0], key[1]), sign = -sign;
            if (key[1] > key[2]) std::swap(key[1], key[2]), sign = -sign;
            if (key[0] > key[1]) std::swap(key[0], key[1]), sign = -sign;
            FaceUse& use = faces[key];
            ++use.count;
            use.orientationSum += sign;
            use.outward = oriented;
        }
        for (int i = 0; i < 4; ++i)
            for (int j = i + 1; j < 4; ++j) edges.emplace(std::min(c[i], c[j]), std::max(c[i], c[j]));
    }
    std::size_t boundary = 0, outside = 0, badShared = 0;
    for (const auto& [key, use] : faces) {
        if (use.count == 2) {
            if (use.orientationSum != 0) ++badShared; // the two cells must lie on opposite sides
            continue;
        }
        EXPECT_EQ(use.count, 1) << "a triangle shared by more than two cells";
        ++boundary;
        const auto& f = use.outward;
        for (std::size_t q = 0; q < p.size(); ++q)
            if (orient(p[f[0]], p[f[1]], p[f[2]], p[q]) > 1e-12) ++outside;
    }
    EXPECT_EQ(badShared, 0u) << "overlapping cells";
    EXPECT_EQ(outside, 0u) << "points outside the boundary of the tetrahedra";
    const auto v = static_cast<long long>(vertices), e = static_cast<long long>(edges.size()),
               f = static_cast<long long>(faces.size()), t = static_cast<long long>(cells.size());
    EXPECT_EQ(v - e + f - t, 1) << "Euler characteristic of a ball";
    return boundary;
}

void expectValidAdjacency(const Adjacency& adj, std::size_t n) {
    ASSERT_EQ(adj.offsets.size(), n + 1);
    EXPECT_EQ(adj.offsets.front(), 0u);
    EXPECT_EQ(adj.offsets.back(), adj.neighbours.size());
    for (std::size_t i = 0; i < n; ++i) {
        auto row = adj.neighboursOf(i);
        EXPECT_TRUE(std::is_sorted(row.begin(), row.end()));
        EXPECT_EQ(std::adjacent_find(row.begin(), row.end()), row.end()) << "repeated neighbour of " << i;
        for (std::uint32_t j : row) {
            ASSERT_LT(j, n);
            EXPECT_NE(j, i) << "self loop";
            auto other = adj.neighboursOf(j);
            EXPECT_TRUE(std::binary_search(other.begin(), other.end(), static_cast<std::uint32_t>(i)))
                << "edge " << i << "-" << j << " is not symmetric";
        }
    }
}

// ---- delaunayTetrahedra -------------------------------------------------------------------------------

TEST(Delaunay3d, CubeCornersTileTheUnitCube) {
    const auto p = cubeCorners();
    const Tetrahedra t = delaunayTetrahedra(p);
    EXPECT_EQ(t.dimension, 3);
    EXPECT_EQ(t.duplicatePoints, 0u);
    ASSERT_GE(t.cells.size(), 5u);
    ASSERT_LE(t.cells.size(), 6u);
    for (const Tet& c : t.cells) EXPECT_GT(orient(p[c[0]], p[c[1]], p[c[2]], p[c[3]]), 0.0);
    EXPECT_NEAR(totalVolume(p, t.cells), 1.0, 1e-12);
    expectTilesConvexHull(p, t.cells, 8);
}

TEST(Delaunay3d, RandomPointsWithCubeCornersFillTheCube) {
    auto p = randomPoints(3000, 7);
    for (const glm::vec3& c : cubeCorners()) p.push_back(c);
    const Tetrahedra t = delaunayTetrahedra(p);
    EXPECT_EQ(t.dimension, 3);
    EXPECT_EQ(t.duplicatePoints, 0u);
    EXPECT_NEAR(totalVolume(p, t.cells), 1.0, 1e-9);
    // Every point is a vertex of some cell.
    std::vector<char> used(p.size(), 0);
    for (const Tet& c : t.cells)
        for (std::uint32_t v : c) used[v] = 1;
    EXPECT_EQ(std::count(used.begin(), used.end(), 1), static_cast<long>(p.size()));
    // About 6.5 cells per point for uniform random points.
    const double perPoint = double(t.cells.size()) / double(p.size());
    EXPECT_GT(perPoint, 5.5);
    EXPECT_LT(perPoint, 7.0);
    expectTilesConvexHull(p, t.cells, p.size());
}

TEST(Delaunay3d, EmptyCircumspheres) {
    // The Delaunay property itself, brute force: no point lies strictly inside a cell's circumsphere.
    const auto p = randomPoints(300, 11);
    const Tetrahedra t = delaunayTetrahedra(p);
    ASSERT_FALSE(t.cells.empty());
    std::size_t violations = 0;
    for (const Tet& c : t.cells) {
        // Circumcentre by solving 2 (b-a).x = |b|^2 - |a|^2 etc., in double.
        const glm::dvec3 a(p[c[0]]), b(p[c[1]]), cc(p[c[2]]), d(p[c[3]]);
        const glm::dvec3 u = b - a, v = cc - a, w = d - a;
        const double det = 2.0 * glm::dot(u, glm::cross(v, w));
        const glm::dvec3 centre = a + (glm::dot(u, u) * glm::cross(v, w) + glm::dot(v, v) * glm::cross(w, u) +
                                       glm::dot(w, w) * glm::cross(u, v)) /
                                          det;
        const double r2 = glm::dot(centre - a, centre - a);
        for (std::size_t q = 0; q < p.size(); ++q) {
            if (q == c[0] || q == c[1] || q == c[2] || q == c[3]) continue;
            const glm::dvec3 x = glm::dvec3(p[q]) - centre;
            if (glm::dot(x, x) < r2 * (1.0 - 1e-9)) ++violations;
        }
    }
    EXPECT_EQ(violations, 0u);
}

TEST(Delaunay3d, DuplicatesAreMergedIntoTheLowestIndex) {
    auto p = randomPoints(500, 3);
    // 100 exact copies, each right after its original: the copies are the unused ones.
    std::vector<std::uint32_t> expectedUnused;
    std::vector<glm::vec3> withCopies;
    for (std::size_t i = 0; i < p.size(); ++i) {
        withCopies.push_back(p[i]);
        if (i % 5 == 0) {
            withCopies.push_back(p[i]);
            expectedUnused.push_back(static_cast<std::uint32_t>(withCopies.size() - 1));
        }
    }
    const Tetrahedra t = delaunayTetrahedra(withCopies);
    EXPECT_EQ(t.duplicatePoints, 100u);
    std::vector<char> used(withCopies.size(), 0);
    for (const Tet& c : t.cells)
        for (std::uint32_t v : c) used[v] = 1;
    for (std::uint32_t u : expectedUnused) EXPECT_FALSE(used[u]) << "duplicate " << u << " is in a cell";
    EXPECT_EQ(std::count(used.begin(), used.end(), 1), 500);
    // The same cells, up to renumbering, as without the copies: same count and same volume.
    const Tetrahedra plain = delaunayTetrahedra(p);
    EXPECT_EQ(plain.cells.size(), t.cells.size());
    EXPECT_NEAR(totalVolume(p, plain.cells), totalVolume(withCopies, t.cells), 1e-12);

    const Adjacency adj = delaunayAdjacency(withCopies);
    EXPECT_EQ(adj.duplicatePoints, 100u);
    for (std::uint32_t u : expectedUnused) EXPECT_EQ(adj.degree(u), 0u);
    expectValidAdjacency(adj, withCopies.size());
}

TEST(Delaunay3d, FewerThanFourPointsGiveNoCells) {
    const auto p = randomPoints(3, 1);
    for (std::size_t n = 0; n <= 3; ++n) {
        const std::span<const glm::vec3> s(p.data(), n);
        const Tetrahedra t = delaunayTetrahedra(s);
        EXPECT_TRUE(t.cells.empty()) << n << " points";
        EXPECT_EQ(t.dimension, static_cast<int>(n) - 1) << n << " points";
        const Adjacency adj = delaunayAdjacency(s);
        EXPECT_EQ(adj.pointCount(), n);
        // 2 points: one edge; 3 points: a triangle.
        EXPECT_EQ(adj.edgeCount(), n < 2 ? 0u : (n == 2 ? 1u : 3u)) << n << " points";
        expectValidAdjacency(adj, n);
    }
}

// Andrew's monotone chain: the number of vertices of the 2D convex hull (strictly convex corners).
std::size_t hullVertexCount(std::vector<glm::dvec2> p) {
    std::sort(p.begin(), p.end(), [](auto a, auto b) { return std::tie(a.x, a.y) < std::tie(b.x, b.y); });
    auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<glm::dvec2> h(2 * p.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    return k - 1;
}

TEST(Delaunay3d, CoplanarPointsGiveNoCellsButTheirPlanarEdges) {
    // Points on the tilted plane z = 0.25 x + 0.5 y (exact in float for these 12-bit coordinates).
    std::mt19937 rng(9);
    std::vector<glm::vec3> p;
    std::vector<glm::dvec2> planar;
    for (int i = 0; i < 400; ++i) {
        const float x = float(rng() >> 20) / 4096.0f, y = float(rng() >> 20) / 4096.0f;
        p.emplace_back(x, y, 0.25f * x + 0.5f * y);
        planar.emplace_back(x, y);
    }
    const Tetrahedra t = delaunayTetrahedra(p);
    EXPECT_TRUE(t.cells.empty());
    EXPECT_EQ(t.dimension, 2);
    const Adjacency adj = delaunayAdjacency(p);
    EXPECT_EQ(adj.dimension, 2);
    expectValidAdjacency(adj, p.size());
    // A triangulation of V points with h hull vertices has 3V - 3 - h edges (no duplicates here, and
    // collinear hull points are unlikely at this resolution; they would make h count them too).
    const std::size_t h = hullVertexCount(planar);
    EXPECT_EQ(t.duplicatePoints, 0u);
    EXPECT_EQ(adj.edgeCount(), 3 * p.size() - 3 - h);
    for (std::size_t i = 0; i < p.size(); ++i) EXPECT_GE(adj.degree(i), 2u);
}

TEST(Delaunay3d, CollinearPointsGiveAPath) {
    std::vector<glm::vec3> p;
    // Shuffled positions along a line: the edges must link neighbours along the line.
    std::vector<int> order(50);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(4);
    for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng() % (i + 1)]);
    for (int k : order) p.emplace_back(0.5f + float(k), 2.0f * float(k), -float(k));
    const Tetrahedra t = delaunayTetrahedra(p);
    EXPECT_TRUE(t.cells.empty());
    EXPECT_EQ(t.dimension, 1);
    const Adjacency adj = delaunayAdjacency(p);
    expectValidAdjacency(adj, p.size());
    EXPECT_EQ(adj.edgeCount(), 49u);
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::uint32_t j : adj.neighboursOf(i)) EXPECT_EQ(std::abs(order[i] - order[j]), 1);
}

TEST(Delaunay3d, AllEqualPointsGiveNothing) {
    const std::vector<glm::vec3> p(10, glm::vec3(0.25f, -3.0f, 7.0f));
    const Tetrahedra t = delaunayTetrahedra(p);
    EXPECT_TRUE(t.cells.empty());
    EXPECT_EQ(t.dimension, 0);
    EXPECT_EQ(t.duplicatePoints, 9u);
    const Adjacency adj = delaunayAdjacency(p);
    EXPECT_EQ(adj.edgeCount(), 0u);
    EXPECT_EQ(adj.pointCount(), 10u);
}

TEST(Delaunay3d, NonFiniteCoordinatesAreRejected) {
    auto p = randomPoints(20, 2);
    p[13].y = std::numeric_limits<float>::quiet_NaN();
    try {
        delaunayTetrahedra(p);
        FAIL() << "no exception";
    } catch (const RangeError& e) {
        EXPECT_NE(std::string(e.what()).find("point 13"), std::string::npos) << e.what();
    }
    p[13].y = std::numeric_limits<float>::infinity();
    EXPECT_THROW(delaunayAdjacency(p), RangeError);
}

TEST(Delaunay3d, AdjacencyMatchesTheCellsEdges) {
    const auto p = randomPoints(5000, 21);
    const Tetrahedra t = delaunayTetrahedra(p);
    const Adjacency adj = delaunayAdjacency(p);
    expectValidAdjacency(adj, p.size());
    std::set<std::pair<std::uint32_t, std::uint32_t>> expected;
    for (const Tet& c : t.cells)
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j)
                if (i != j) expected.emplace(c[i], c[j]);
    std::set<std::pair<std::uint32_t, std::uint32_t>> got;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::uint32_t j : adj.neighboursOf(i)) got.emplace(static_cast<std::uint32_t>(i), j);
    EXPECT_EQ(got, expected);
    EXPECT_EQ(adjacencyFromTetrahedra(t.cells, p.size()).neighbours, adj.neighbours);

    // Mean degree of random 3D points is about 15.5 (less near the boundary at this size).
    const double mean = double(adj.neighbours.size()) / double(p.size());
    std::size_t minDegree = SIZE_MAX, maxDegree = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        minDegree = std::min(minDegree, adj.degree(i));
        maxDegree = std::max(maxDegree, adj.degree(i));
    }
    std::printf("adjacency of 5000 random points: mean degree %.2f, min %zu, max %zu\n", mean, minDegree,
                maxDegree);
    EXPECT_GT(mean, 13.5);
    EXPECT_LT(mean, 16.0);
    EXPECT_GE(minDegree, 4u);
}

TEST(Delaunay3d, AdjacencyFromTetrahedraRejectsBadIndices) {
    const std::vector<Tet> cells = {{0, 1, 2, 3}, {0, 1, 2, 9}};
    EXPECT_THROW(adjacencyFromTetrahedra(cells, 5), RangeError);
    const Adjacency adj = adjacencyFromTetrahedra(std::span(cells.data(), 1), 5);
    EXPECT_EQ(adj.edgeCount(), 6u);
    EXPECT_EQ(adj.degree(4), 0u);
    expectValidAdjacency(adj, 5);
}

TEST(Delaunay3d, Timing100kPoints) {
    // Printed, not asserted (REFERENCE.md: about 0.7 s for the cells, 0.45 s more for the adjacency).
    const auto p = randomPoints(100000, 99);
    auto t0 = std::chrono::steady_clock::now();
    const Tetrahedra t = delaunayTetrahedra(p);
    auto t1 = std::chrono::steady_clock::now();
    const Adjacency adj = adjacencyFromTetrahedra(t.cells, p.size());
    auto t2 = std::chrono::steady_clock::now();
    std::printf("100K random points: %zu cells in %.3f s, adjacency (mean degree %.2f) in %.3f s\n",
                t.cells.size(), std::chrono::duration<double>(t1 - t0).count(),
                double(adj.neighbours.size()) / double(p.size()), std::chrono::duration<double>(t2 - t1).count());
    EXPECT_EQ(t.duplicatePoints, 0u);
    EXPECT_GT(t.cells.size(), 600000u);
}

// ---- Demo scenes ----------------------------------------------------------------------------------------

TEST(DemoScenes, NamesRoundTrip) {
    for (DemoScene s : {DemoScene::Halos, DemoScene::MarschnerLobb, DemoScene::BoundaryLayer})
        EXPECT_EQ(demoSceneFromName(demoSceneName(s)), s);
    EXPECT_EQ(demoSceneName(DemoScene::Halos), "halos");
    EXPECT_EQ(demoSceneName(DemoScene::MarschnerLobb), "marschner-lobb");
    EXPECT_EQ(demoSceneName(DemoScene::BoundaryLayer), "boundary-layer");
    EXPECT_FALSE(demoSceneFromName("Halos").has_value());
    EXPECT_FALSE(demoSceneFromName("").has_value());
    EXPECT_FALSE(demoSceneFromName("marschner_lobb").has_value());
}

TEST(DemoScenes, ExactPointCounts) {
    for (DemoScene s : {DemoScene::Halos, DemoScene::MarschnerLobb})
        for (std::size_t n : {4u, 5u, 999u, 1000u, 1001u, 12345u}) {
            const Volume v = generateDemoScene({.scene = s, .points = n, .seed = 3});
            EXPECT_EQ(v.pointCount(), n) << demoSceneName(s);
            for (const Field& f : v.fields) EXPECT_EQ(f.values.size(), n) << f.name;
            EXPECT_EQ(v.format, "Slabcast demo scene");
        }
}

TEST(DemoScenes, DescriptionsReadBackAsTheirOptions) {
    const DemoOptions options{.scene = DemoScene::MarschnerLobb, .points = 5000, .seed = 9, .tetrahedra = true};
    const Volume v = generateDemoScene({.scene = DemoScene::MarschnerLobb, .points = 500, .seed = 9});
    EXPECT_EQ(v.sourcePath, "demo:marschner-lobb?points=500&seed=9");
    const DemoOptions back = demoOptionsFromDescription(std::string_view(v.sourcePath).substr(5));
    EXPECT_EQ(back.scene, DemoScene::MarschnerLobb);
    EXPECT_EQ(back.points, 500u);
    EXPECT_EQ(back.seed, 9u);
    EXPECT_FALSE(back.tetrahedra);
    const DemoOptions all = demoOptionsFromDescription("marschner-lobb?points=5000&seed=9&tetrahedra=1");
    EXPECT_EQ(all.points, options.points);
    EXPECT_TRUE(all.tetrahedra);
    // A bare name keeps the defaults it is given.
    const DemoOptions bare = demoOptionsFromDescription("boundary-layer", {.points = 1234, .seed = 3});
    EXPECT_EQ(bare.scene, DemoScene::BoundaryLayer);
    EXPECT_EQ(bare.points, 1234u);
    EXPECT_EQ(bare.seed, 3u);
    for (const char* bad : {"nebula", "halos?points=3", "halos?points=abc", "halos?points=", "halos?points=5e3",
                            "halos?colour=red", "halos?tetrahedra=2", "halos?seed=-1", "halos?points=100000001"}) {
        try {
            demoOptionsFromDescription(bad);
            ADD_FAILURE() << "no error for " << bad;
        } catch (const RangeError& e) {
            const std::string what = e.what();
            const std::string_view text(bad);
            const std::string part(text.substr(text.find('?') == std::string_view::npos ? 0 : text.find('?') + 1));
            EXPECT_NE(what.find(part), std::string::npos) << what;
        }
    }
}

TEST(DemoScenes, PointCountOutsideRangeThrows) {
    for (std::size_t n : {std::size_t{0}, std::size_t{3}, std::size_t{100'000'001}})
        for (DemoScene s : {DemoScene::Halos, DemoScene::MarschnerLobb}) {
            try {
                generateDemoScene({.scene = s, .points = n});
                FAIL() << "no exception for " << n;
            } catch (const RangeError& e) {
                EXPECT_NE(std::string(e.what()).find(std::to_string(n)), std::string::npos) << e.what();
            }
        }
}

bool sameBytes(const Volume& a, const Volume& b) {
    if (a.pointCount() != b.pointCount() || a.fields.size() != b.fields.size() || a.origin != b.origin)
        return false;
    if (std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)) != 0)
        return false;
    for (std::size_t f = 0; f < a.fields.size(); ++f)
        if (a.fields[f].name != b.fields[f].name ||
            std::memcmp(a.fields[f].values.data(), b.fields[f].values.data(), a.fields[f].values.size() * 4) != 0)
            return false;
    return a.cells.connectivity == b.cells.connectivity;
}

TEST(DemoScenes, DeterministicGivenTheSeed) {
    for (DemoScene s : {DemoScene::Halos, DemoScene::MarschnerLobb}) {
        const Volume a = generateDemoScene({.scene = s, .points = 20000, .seed = 5});
        const Volume b = generateDemoScene({.scene = s, .points = 20000, .seed = 5});
        const Volume c = generateDemoScene({.scene = s, .points = 20000, .seed = 6});
        EXPECT_TRUE(sameBytes(a, b)) << demoSceneName(s);
        EXPECT_FALSE(sameBytes(a, c)) << demoSceneName(s);
        EXPECT_EQ(a.sourcePath, "demo:" + std::string(demoSceneName(s)) + "?points=20000&seed=5");
    }
    const Volume t1 = generateDemoScene({.points = 3000, .seed = 2, .tetrahedra = true});
    const Volume t2 = generateDemoScene({.points = 3000, .seed = 2, .tetrahedra = true});
    EXPECT_TRUE(sameBytes(t1, t2));
    EXPECT_EQ(t1.sourcePath, "demo:halos?points=3000&seed=2&tetrahedra=1");
}

// Nearest-neighbour distances among all points, by a sweep over the points sorted by x (exact; fast
// enough for the few thousand queries below).
class NearestNeighbour {
public:
    explicit NearestNeighbour(std::vector<glm::vec3> p) : m_p(std::move(p)) {
        std::sort(m_p.begin(), m_p.end(), [](const glm::vec3& a, const glm::vec3& b) { return a.x < b.x; });
    }
    double distance(const glm::vec3& q) const {
        auto it = std::lower_bound(m_p.begin(), m_p.end(), q.x, [](const glm::vec3& a, float x) { return a.x < x; });
        double best = std::numeric_limits<double>::infinity();
        auto visit = [&](const glm::vec3& c) {
            const double dx = double(c.x) - q.x;
            if (dx * dx >= best) return false;
            const double d = dx * dx + (double(c.y) - q.y) * (double(c.y) - q.y) + (double(c.z) - q.z) * (double(c.z) - q.z);
            if (d > 0 && d < best) best = d;
            return true;
        };
        for (auto j = it; j != m_p.end() && visit(*j); ++j) {}
        for (auto j = it; j != m_p.begin() && visit(*(j - 1)); --j) {}
        return std::sqrt(best);
    }

private:
    std::vector<glm::vec3> m_p;
};

// Median nearest-neighbour spacing (among all points) of the points whose density lies in the quantiles
// [lo, hi) of the density field.
double medianSpacingOfDensityQuantile(const Volume& v, const NearestNeighbour& nn, double lo, double hi) {
    const Field* d = v.findField("density");
    std::vector<std::uint32_t> order(v.pointCount());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return d->values[a] < d->values[b]; });
    std::vector<double> dist;
    for (std::size_t k = std::size_t(lo * order.size()); k < std::size_t(hi * order.size()); ++k)
        dist.push_back(nn.distance(v.positions[order[k]]));
    std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
    return dist[dist.size() / 2];
}

TEST(DemoScenes, HalosFieldsSpanManyDecades) {
    const Volume v = generateDemoScene({.points = 200000});
    EXPECT_EQ(v.sourcePath, "demo:halos?points=200000&seed=1");
    for (const char* name : {"density", "temperature", "amr_level", "velocity_Magnitude", "velocity_X",
                             "velocity_Y", "velocity_Z"})
        ASSERT_NE(v.findField(name), nullptr) << name;
    const FieldStats& rho = v.findField("density")->stats;
    EXPECT_EQ(rho.nanCount + rho.infCount, 0u);
    EXPECT_GT(rho.min, 0.0);
    const double decades = std::log10(rho.max / rho.min);
    const FieldStats& temp = v.findField("temperature")->stats;
    const FieldStats& level = v.findField("amr_level")->stats;
    const FieldStats& speed = v.findField("velocity_Magnitude")->stats;
    std::printf("halos 200K: density %.3g .. %.3g (%.1f decades), temperature %.3g .. %.3g K, AMR levels %g .. "
                "%g, speed %.3g .. %.3g km/s\n",
                rho.min, rho.max, decades, temp.min, temp.max, level.min, level.max, speed.min, speed.max);
    EXPECT_GE(decades, 6.0);
    EXPECT_GT(temp.min, 100.0);
    EXPECT_LT(temp.max, 1e9);
    EXPECT_GE(std::log10(temp.max / temp.min), 2.0);
    EXPECT_EQ(level.min, 0.0);
    EXPECT_GE(level.max, 6.0);
    EXPECT_GT(speed.max, 100.0);
    for (const Field& f : v.fields) EXPECT_EQ(f.stats.nanCount + f.stats.infCount, 0u) << f.name;
    // Inside the unit box.
    EXPECT_GE(v.bounds().min.x, 0.0);
    EXPECT_LE(v.bounds().max.z, 1.0);
    EXPECT_GT(v.bounds().size().x, 0.9);
    // Point density follows matter density: the median density at the points is far above the mean (1).
    std::vector<float> sorted = v.findField("density")->values;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    EXPECT_GT(sorted[sorted.size() / 2], 10.0f);
}

TEST(DemoScenes, HalosSpacingSpansThreeDecades) {
    // Voids against halo cores: the sparsest 1% of the points (by density) against the densest 0.1%.
    for (std::size_t n : {20000u, 200000u}) {
        const Volume v = generateDemoScene({.points = n});
        const SpacingStats& s = v.spacing();
        const NearestNeighbour nn(v.positions);
        const double sparse1 = medianSpacingOfDensityQuantile(v, nn, 0.0, 0.01);
        const double dense01 = medianSpacingOfDensityQuantile(v, nn, 0.999, 1.0);
        const double sparse10 = medianSpacingOfDensityQuantile(v, nn, 0.0, 0.1);
        const double dense05 = medianSpacingOfDensityQuantile(v, nn, 0.995, 1.0);
        std::printf("halos %zu: NN spacing min %.3g median %.3g max %.3g (max/min %.0f); median spacing of the "
                    "sparsest 1%% %.3g / densest 0.1%% %.3g = %.0f; sparsest 10%% / densest 0.5%% = %.0f\n",
                    n, s.min, s.median, s.max, s.max / s.min, sparse1, dense01, sparse1 / dense01,
                    sparse10 / dense05);
        EXPECT_GE(s.max / s.min, 1000.0);
        EXPECT_GE(sparse1 / dense01, 1000.0);
        EXPECT_GE(sparse10 / dense05, 300.0);
        EXPECT_EQ(s.duplicates, 0u);
        EXPECT_TRUE(v.warnings.empty());
    }
}

TEST(DemoScenes, MarschnerLobbValues) {
    const Volume v = generateDemoScene({.scene = DemoScene::MarschnerLobb, .points = 50000, .seed = 4});
    const Field* f = v.findField("marschner_lobb");
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(v.fields.size(), 1u);
    EXPECT_GE(f->stats.min, 0.0);
    EXPECT_LE(f->stats.max, 1.0);
    EXPECT_LT(f->stats.min, 0.05);
    EXPECT_GT(f->stats.max, 0.95);
    EXPECT_GE(v.bounds().min.x, -1.0);
    EXPECT_LE(v.bounds().max.y, 1.0);
    EXPECT_GT(v.bounds().size().z, 1.9);
    // The formula at the points (Marschner & Lobb 1994, f_M = 6, alpha = 0.25).
    for (std::size_t i = 0; i < v.pointCount(); i += 997) {
        const glm::dvec3 p = v.absolutePosition(i);
        const double r = std::hypot(p.x, p.y);
        const double expected = (1.0 - std::sin(M_PI * p.z / 2.0) +
                                 0.25 * (1.0 + std::cos(2.0 * M_PI * 6.0 * std::cos(M_PI * r / 2.0)))) /
                                2.5;
        EXPECT_NEAR(f->values[i], expected, 1e-6) << "point " << i;
    }
    EXPECT_TRUE(v.warnings.empty());
}

TEST(DemoScenes, MarschnerLobbIsAJitteredGrid) {
    // 1000 = 10^3: exactly one point in every cell of the 10^3 grid over [-1,1]^3.
    const Volume v = generateDemoScene({.scene = DemoScene::MarschnerLobb, .points = 1000, .seed = 8});
    std::vector<int> perCell(1000, 0);
    for (std::size_t i = 0; i < v.pointCount(); ++i) {
        const glm::dvec3 p = (v.absolutePosition(i) + 1.0) * 5.0;
        const auto c = glm::clamp(glm::ivec3(glm::floor(p)), glm::ivec3(0), glm::ivec3(9));
        ++perCell[(c.z * 10 + c.y) * 10 + c.x];
    }
    EXPECT_EQ(std::count(perCell.begin(), perCell.end(), 1), 1000);
    // 1001 points: an 11^3 grid with 330 empty cells.
    const Volume w = generateDemoScene({.scene = DemoScene::MarschnerLobb, .points = 1001, .seed = 8});
    std::vector<int> cells11(1331, 0);
    for (std::size_t i = 0; i < w.pointCount(); ++i) {
        const glm::dvec3 p = (w.absolutePosition(i) + 1.0) * 5.5;
        const auto c = glm::clamp(glm::ivec3(glm::floor(p)), glm::ivec3(0), glm::ivec3(10));
        ++cells11[(c.z * 11 + c.y) * 11 + c.x];
    }
    EXPECT_EQ(std::count(cells11.begin(), cells11.end(), 0), 330);
    EXPECT_EQ(*std::max_element(cells11.begin(), cells11.end()), 1);
}

void expectTetrahedraCoverHull(const Volume& v) {
    ASSERT_FALSE(v.cells.empty());
    std::vector<Tet> cells;
    for (std::size_t c = 0; c < v.cells.size(); ++c) {
        ASSERT_EQ(v.cells.types[c], CellType::Tetra);
        const auto k = v.cells.corners(c);
        ASSERT_EQ(k.size(), 4u);
        cells.push_back({k[0], k[1], k[2], k[3]});
    }
    const std::size_t boundary = expectTilesConvexHull(v.positions, cells, v.pointCount());
    EXPECT_GT(boundary, 0u);
}

TEST(DemoScenes, TetrahedraOptionCoversTheConvexHull) {
    const Volume ml = generateDemoScene({.scene = DemoScene::MarschnerLobb, .points = 2000, .tetrahedra = true});
    expectTetrahedraCoverHull(ml);
    const Volume halos = generateDemoScene({.points = 2000, .tetrahedra = true});
    expectTetrahedraCoverHull(halos);
    const Volume none = generateDemoScene({.points = 2000});
    EXPECT_TRUE(none.cells.empty());
}

TEST(DemoScenes, TimingOneMillionHalos) {
    // Printed, not asserted: speed belongs to benchmarks. Includes Volume::finalize (field statistics and
    // the nearest-neighbour spacing).
    const auto t0 = std::chrono::steady_clock::now();
    const Volume v = generateDemoScene({.points = 1000000, .seed = 1});
    const auto t1 = std::chrono::steady_clock::now();
    const Volume ml = generateDemoScene({.scene = DemoScene::MarschnerLobb, .points = 1000000, .seed = 1});
    const auto t2 = std::chrono::steady_clock::now();
    const Volume small = generateDemoScene({.points = 100000, .seed = 1});
    const auto t3 = std::chrono::steady_clock::now();
    const SpacingStats spacing = computeSpacing(v.positions); // the bulk of finalize()
    const auto t4 = std::chrono::steady_clock::now();
    auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    std::printf("1M halos points in %.3f s (100K in %.3f s); 1M Marschner-Lobb points in %.3f s; all with "
                "Volume::finalize, whose nearest-neighbour spacing alone takes %.3f s per 1M\n",
                seconds(t0, t1), seconds(t2, t3), seconds(t1, t2), seconds(t3, t4));
    EXPECT_EQ(spacing.sampled, v.spacing().sampled);
    EXPECT_EQ(v.pointCount(), 1000000u);
    EXPECT_EQ(ml.pointCount(), 1000000u);
    EXPECT_EQ(small.pointCount(), 100000u);
}

// ---- Boundary layer -------------------------------------------------------------------------------------

TEST(DemoScenes, BoundaryLayerIsAGradedDiscOfHexahedraAroundAPost) {
    const Volume v = generateDemoScene({.scene = DemoScene::BoundaryLayer, .points = 200000});
    // A whole (nr, 3 nr, nr / 2) grid near the request: nr = 51 gives 51 x 153 x 26 = 202,878 points.
    EXPECT_EQ(v.pointCount(), 202878u);
    EXPECT_EQ(v.cells.size(), 50u * 153u * 25u);
    EXPECT_EQ(v.sourcePath, "demo:boundary-layer?points=200000&seed=1");
    // Every cell a hexahedron in VTK's order: corner 0's edges to corners 1, 3 and 4 are right-handed.
    for (std::size_t c = 0; c < v.cells.size(); ++c) {
        ASSERT_EQ(v.cells.types[c], CellType::Hexahedron);
        const std::uint32_t* k = v.cells.connectivity.data() + v.cells.offsets[c];
        const glm::dvec3 p0 = v.absolutePosition(k[0]);
        const double jacobian = glm::dot(glm::cross(v.absolutePosition(k[1]) - p0, v.absolutePosition(k[3]) - p0),
                                         v.absolutePosition(k[4]) - p0);
        ASSERT_GT(jacobian, 0.0) << "cell " << c;
    }
    // Radii from the post (0.25) to the rim (1), the first step a quarter of the thinnest thermal layer, the
    // steps growing to the rim.
    std::vector<double> radii;
    for (std::size_t i = 0; i < 51; ++i) radii.push_back(glm::length(glm::dvec2(v.absolutePosition(i))));
    EXPECT_NEAR(radii.front(), 0.25, 1e-6);
    EXPECT_NEAR(radii.back(), 1.0, 1e-6);
    EXPECT_NEAR(radii[1] - radii[0], 0.00125, 1e-6);
    EXPECT_GT((radii[50] - radii[49]) / (radii[1] - radii[0]), 30.0);
    for (std::size_t i = 1; i + 1 < radii.size(); ++i) EXPECT_GT(radii[i + 1] - radii[i], radii[i] - radii[i - 1]);
    // Its boundary: the rim, the post's wall and the two annular faces, no seam where theta wraps. The
    // polygonal cylinders of 153 sides hold 1 - sin(2 pi / 153) / (2 pi / 153) = 0.03% less area.
    const BoundarySurface s = boundaryOfCells(v);
    double area = 0.0;
    for (std::size_t t = 0; t < s.triangles.size(); t += 3) {
        const glm::dvec3 a = s.positions[s.triangles[t]], b = s.positions[s.triangles[t + 1]],
                         c = s.positions[s.triangles[t + 2]];
        area += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    const double exact = 2.0 * M_PI * (1.0 + 0.25) * 0.4 + 2.0 * M_PI * (1.0 - 0.0625);
    EXPECT_NEAR(area / exact, 1.0, 1e-3);
    EXPECT_EQ(s.triangles.size() / 3, 2u * (2u * 153u * 25u + 2u * 153u * 50u));
}

TEST(DemoScenes, BoundaryLayerFields) {
    const Volume v = generateDemoScene({.scene = DemoScene::BoundaryLayer, .points = 20000});
    const Field* temperature = v.findField("temperature");
    const Field* speed = v.findField("speed");
    const Field* pressure = v.findField("pressure");
    ASSERT_TRUE(temperature && speed && pressure);
    EXPECT_EQ(v.fields.front().name, "temperature"); // the default field shows the thin layer
    for (std::size_t p = 0; p < v.pointCount(); ++p) {
        const glm::dvec3 x = v.absolutePosition(p);
        const double r = glm::length(glm::dvec2(x));
        const double t = std::atan2(x.y, x.x);
        if (r < 0.25 + 1e-6) { // the post's wall: hottest, at rest
            EXPECT_NEAR(temperature->values[p], 700.0, 0.1);
            EXPECT_NEAR(speed->values[p], 0.0, 1e-3);
            // Potential flow's pressure coefficient on a cylinder: 1 - 4 sin^2 t.
            EXPECT_NEAR(pressure->values[p], 1.0 - 4.0 * std::sin(t) * std::sin(t), 1e-3);
        }
        if (r > 1.0 - 1e-6) { // the rim: the free stream's temperature, about its speed
            EXPECT_NEAR(temperature->values[p], 300.0, 1e-3);
            EXPECT_NEAR(speed->values[p], 1.0, 0.07);
        }
    }
    // The thermal layer is twice as thick downstream (t = 0) as upstream (t = pi): at the same radius the
    // downstream point is hotter.
    const std::size_t nr = 24, nt = 72; // 20,000 requested: nr = round(cbrt(20000 / 1.5)) = 24
    ASSERT_EQ(v.pointCount(), nr * nt * 12);
    const std::size_t i = 3; // a few cells off the wall
    EXPECT_GT(temperature->values[i], temperature->values[(nt / 2) * nr + i] + 20.0f);
    EXPECT_TRUE(v.warnings.empty());
}

TEST(DemoScenes, BoundaryLayerSmallestGrid) {
    const Volume v = generateDemoScene({.scene = DemoScene::BoundaryLayer, .points = 4});
    EXPECT_EQ(v.pointCount(), 4u * 12u * 2u);
    EXPECT_EQ(v.cells.size(), 3u * 12u * 1u);
}

} // namespace
} // namespace slabcast
