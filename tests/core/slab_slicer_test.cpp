// SPDX-License-Identifier: BSD-3-Clause
// Tests of stages 1 and 2 of the slab pipeline: the view transform (pipeline/transform) and the adaptive
// slab slicer (pipeline/slab_slicer).
#include "test_support.h"

#include "data/error.h"
#include "demo/demo_scenes.h"
#include "model/camera.h"
#include "model/transfer_function.h"
#include "pipeline/slab_slicer.h"
#include "pipeline/transform.h"

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

namespace slabcast {
namespace {

// Uniform in [0, 1) from one raw draw (24 bits: exact in float).
float unit(std::mt19937& rng) {
    return static_cast<float>(rng() >> 8) * (1.0f / 16777216.0f);
}

ViewPoints fromZ(const std::vector<float>& z) {
    ViewPoints p;
    p.resize(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) {
        p.x[i] = float(i % 7);
        p.y[i] = float(i % 11);
        p.z[i] = z[i];
        p.index[i] = static_cast<std::uint32_t>(i);
        p.value[i] = 0.5f * float(i);
    }
    return p;
}

// z in [0, 1) uniform, or clustered around a few centres (many decades of density, as in the demo).
ViewPoints randomCloud(std::size_t n, std::uint32_t seed, bool clustered) {
    std::mt19937 rng(seed);
    std::vector<float> z(n);
    for (float& v : z) {
        if (!clustered) {
            v = unit(rng);
        } else {
            const float centre = float(rng() % 5) * 0.2f;
            const float u = unit(rng);
            v = centre + (unit(rng) - 0.5f) * u * u * u * 0.1f;
        }
    }
    return fromZ(z);
}

using PointTuple = std::tuple<std::uint32_t, float, float, float, float>;

std::vector<PointTuple> tuples(const ViewPoints& p) {
    std::vector<PointTuple> t(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
        t[i] = {p.index[i], p.z[i], p.x[i], p.y[i], p.value[i]};
    std::sort(t.begin(), t.end());
    return t;
}

Volume gridVolume(glm::dvec3 corner, double spacing, int n) {
    std::vector<glm::dvec3> points;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                points.push_back(corner + spacing * glm::dvec3(i, j, k));
    Volume v;
    v.setPositions(points);
    std::vector<float> values(points.size());
    for (std::size_t i = 0; i < values.size(); ++i)
        values[i] = float(i);
    v.addField("id", std::move(values));
    return v;
}

// --- transform ------------------------------------------------------------------------------------------

TEST(Transform, MatchesTheViewMatrixAndCarriesIndexAndValue) {
    const Volume v = gridVolume({-1, 2, 5}, 0.25, 6);
    const Camera camera = Camera::isometric(v.bounds());
    ViewPoints out;
    transformToView(v, v.fields[0], camera, out);
    ASSERT_EQ(out.size(), v.pointCount());
    const glm::dmat4 view = camera.viewMatrix();
    for (std::size_t i = 0; i < out.size(); ++i) {
        EXPECT_EQ(out.index[i], i);
        EXPECT_EQ(out.value[i], v.fields[0].values[i]);
        const glm::dvec3 expected(view * glm::dvec4(v.absolutePosition(i), 1.0));
        EXPECT_LT(glm::length(out.viewPosition(i) - expected), 1e-6);
    }
    EXPECT_EQ(out.clipped, 0u);
    EXPECT_EQ(out.nonFinite, 0u);
}

TEST(Transform, KeepsSpacingFarFromTheOrigin) {
    // Data at 1e6 with spacing 1e-3, seen from a framing camera and from the world origin (a telephoto
    // view: view-space coordinates near 1.7e6, where a float steps by 0.125).
    const double spacing = 1e-3;
    const Volume v = gridVolume({1e6, -1e6, 1e6}, spacing, 8);
    Camera framing = Camera::isometric(v.bounds());
    framing.up = {0.3, -0.2, 1.0};
    Camera telephoto;
    telephoto.eye = {0, 0, 0};
    telephoto.centre = v.bounds().centre();
    telephoto.up = {0, 0, 1};
    telephoto.viewAngle = 1e-4;
    for (const Camera& camera : {framing, telephoto}) {
        ViewPoints out;
        transformToView(v, v.fields[0], camera, out);
        ASSERT_EQ(out.size(), v.pointCount());
        for (std::size_t i = 0; i + 1 < out.size(); ++i) {
            if ((i + 1) % 8 == 0) continue; // neighbours along x only
            const glm::dvec3 a(out.x[i], out.y[i], out.z[i]), b(out.x[i + 1], out.y[i + 1], out.z[i + 1]);
            EXPECT_NEAR(glm::length(b - a), spacing, 1e-3 * spacing);
        }
        // And the absolute view position is right to far better than the spacing.
        const glm::dmat4 view = camera.viewMatrix();
        for (std::size_t i : {std::size_t(0), std::size_t(100), v.pointCount() - 1}) {
            const glm::dvec3 expected(view * glm::dvec4(v.absolutePosition(i), 1.0));
            EXPECT_LT(glm::length(out.viewPosition(i) - expected), 1e-2 * spacing);
        }
    }
}

TEST(Transform, ReusesTheBuffers) {
    const Volume v = gridVolume({0, 0, 0}, 1.0, 10);
    ViewPoints out;
    transformToView(v, v.fields[0], Camera::isometric(v.bounds()), out);
    const float* x = out.x.data();
    const float* z = out.z.data();
    const std::uint32_t* index = out.index.data();
    const float* value = out.value.data();
    transformToView(v, v.fields[0], Camera::axisView(v.bounds(), ViewAxis::PlusY), out);
    EXPECT_EQ(out.x.data(), x);
    EXPECT_EQ(out.z.data(), z);
    EXPECT_EQ(out.index.data(), index);
    EXPECT_EQ(out.value.data(), value);
    // Also after a clipped frame shrank them.
    Bounds half = v.bounds();
    half.max.x = 4.5;
    transformToView(v, v.fields[0], Camera::isometric(v.bounds()), out, half);
    transformToView(v, v.fields[0], Camera::isometric(v.bounds()), out);
    EXPECT_EQ(out.size(), v.pointCount());
    EXPECT_EQ(out.z.data(), z);
}

TEST(Transform, ClipBoxDropsOutsidePoints) {
    const Volume v = gridVolume({10, 20, 30}, 0.5, 12);
    Bounds clip;
    clip.extend({11.0, 21.2, 29.0});
    clip.extend({13.0, 22.0, 32.0}); // bounds inclusive: x 11.0 and 13.0 are on the grid
    ViewPoints out;
    transformToView(v, v.fields[0], Camera::axisView(v.bounds(), ViewAxis::MinusZ), out, clip);
    std::vector<std::uint32_t> expected;
    for (std::size_t i = 0; i < v.pointCount(); ++i) {
        const glm::dvec3 a = v.absolutePosition(i);
        if (a.x >= clip.min.x && a.x <= clip.max.x && a.y >= clip.min.y && a.y <= clip.max.y &&
            a.z >= clip.min.z && a.z <= clip.max.z)
            expected.push_back(static_cast<std::uint32_t>(i));
    }
    EXPECT_EQ(expected.size(), 5u * 2u * 5u); // x 11..13, y 21.5 and 22, z 30..32
    EXPECT_EQ(out.index, expected);
    EXPECT_EQ(out.clipped, v.pointCount() - expected.size());
    // An empty clip box drops everything.
    transformToView(v, v.fields[0], Camera::isometric(v.bounds()), out, Bounds{});
    EXPECT_TRUE(out.empty());
    EXPECT_EQ(out.clipped, v.pointCount());
}

TEST(Transform, NonFinitePositionsAreDroppedAndCounted) {
    Volume v = gridVolume({0, 0, 0}, 1.0, 3);
    v.positions[4].y = std::numeric_limits<float>::quiet_NaN(); // bypassing setPositions' check
    v.positions[7].z = std::numeric_limits<float>::infinity();
    ViewPoints out;
    transformToView(v, v.fields[0], Camera::isometric(v.bounds()), out);
    EXPECT_EQ(out.size(), v.pointCount() - 2);
    EXPECT_EQ(out.nonFinite, 2u);
    EXPECT_EQ(std::count(out.index.begin(), out.index.end(), 4u), 0);
    EXPECT_EQ(std::count(out.index.begin(), out.index.end(), 7u), 0);
}

TEST(Transform, EmptyVolumeAndBadArguments) {
    Volume empty;
    Field none;
    ViewPoints out = fromZ({1, 2, 3});
    transformToView(empty, none, Camera{}, out);
    EXPECT_TRUE(out.empty());
    const Volume v = gridVolume({0, 0, 0}, 1.0, 3);
    EXPECT_THROW(transformToView(v, none, Camera{}, out), RangeError); // field of another size
    Camera bad;
    bad.eye = bad.centre;
    EXPECT_THROW(transformToView(v, v.fields[0], bad, out), RangeError);
}

// --- slicer ---------------------------------------------------------------------------------------------

TEST(SlabSlicer, KnownLayoutWithPointsOnTheMidPlanes) {
    std::vector<float> z(41);
    for (int i = 0; i <= 40; ++i)
        z[i] = float(40 - i); // reversed, so the partition has to move points
    ViewPoints p = fromZ(z);
    const std::vector<Slab> slabs = sliceSlabs(p, {16, 20, std::nullopt});
    // [0, 40] -> [0, 20) [20, 40] -> [0, 10) [10, 20) [20, 30) [30, 40]: the points at 10, 20 and 30 go to
    // the front half, the point at 40 stays in the frontmost slab.
    ASSERT_EQ(slabs.size(), 4u);
    const std::size_t begins[] = {0, 10, 20, 30, 41};
    for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_EQ(slabs[k].begin, begins[k]);
        EXPECT_EQ(slabs[k].end, begins[k + 1]);
        EXPECT_EQ(slabs[k].zFar, 10.0 * double(k));
        EXPECT_EQ(slabs[k].zNear, 10.0 * double(k + 1));
        EXPECT_EQ(slabs[k].thickness, 10.0);
        EXPECT_EQ(slabs[k].depth, 2);
        for (std::size_t i = slabs[k].begin; i < slabs[k].end; ++i) {
            EXPECT_GE(p.z[i], float(10 * k));
            if (k < 3) {
                EXPECT_LT(p.z[i], float(10 * (k + 1)));
            }
        }
    }
    EXPECT_TRUE(isValid(p, slabs, {16, 20, std::nullopt}));
}

TEST(SlabSlicer, RandomCloudsKeepTheInvariants) {
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
        for (bool clustered : {false, true}) {
            for (std::size_t maxPoints : {std::size_t(16), std::size_t(100), std::size_t(5000)}) {
                SCOPED_TRACE(::testing::Message()
                             << "seed " << seed << " clustered " << clustered << " max " << maxPoints);
                ViewPoints p = randomCloud(20000 + 1000 * seed, seed, clustered);
                const std::vector<PointTuple> before = tuples(p);
                const float* z = p.z.data();
                const float* x = p.x.data();
                const std::uint32_t* index = p.index.data();
                const SlicingParameters params{maxPoints, 12, std::nullopt};
                const std::vector<Slab> slabs = sliceSlabs(p, params);
                EXPECT_TRUE(isValid(p, slabs, params));
                EXPECT_TRUE(isValid(p, slabs));
                // In place: the same buffers, permuted.
                EXPECT_EQ(p.z.data(), z);
                EXPECT_EQ(p.x.data(), x);
                EXPECT_EQ(p.index.data(), index);
                EXPECT_EQ(tuples(p), before);
                // The stop rule, spelled out.
                for (const Slab& s : slabs)
                    EXPECT_TRUE(s.size() <= maxPoints || s.depth == 12);
                EXPECT_GT(slabs.size(), 1u);
            }
        }
    }
}

TEST(SlabSlicer, HalosScene) {
    DemoOptions options;
    options.scene = DemoScene::Halos;
    options.points = 60000;
    options.seed = 3;
    const Volume v = generateDemoScene(options);
    const Field* density = v.findField("density");
    ASSERT_NE(density, nullptr);
    ViewPoints p;
    for (const Camera& camera : {Camera::isometric(v.bounds()), Camera::axisView(v.bounds(), ViewAxis::PlusX),
                                 Camera::axisView(v.bounds(), ViewAxis::MinusZ, Projection::Orthographic)}) {
        transformToView(v, *density, camera, p);
        const std::vector<PointTuple> before = tuples(p);
        const SlicingParameters params{1000, 20, std::nullopt};
        const std::vector<Slab> slabs = sliceSlabs(p, params);
        EXPECT_TRUE(isValid(p, slabs, params));
        EXPECT_EQ(tuples(p), before);
        EXPECT_GE(slabs.size(), 60u);
        // The value still belongs to its point after the permutation.
        for (std::size_t i = 0; i < p.size(); i += 97)
            EXPECT_EQ(p.value[i], density->values[p.index[i]]);
    }
}

TEST(SlabSlicer, TargetSlabCountGivesASensibleNumberOfSlabs) {
    DemoOptions options;
    options.points = 100000;
    const Volume halos = generateDemoScene(options);
    ViewPoints p;
    transformToView(halos, halos.fields[0], Camera::isometric(halos.bounds()), p);
    for (int target : {1, 10, 40, 100}) {
        SCOPED_TRACE(target);
        const SlicingParameters params{16, 30, target};
        EXPECT_EQ(effectiveMaxPointsPerSlab(params, p.size()),
                  std::max<std::size_t>(16, (100000 + target - 1) / target));
        ViewPoints q = p;
        const std::vector<Slab> slabs = sliceSlabs(q, params);
        EXPECT_TRUE(isValid(q, slabs, params));
        EXPECT_GE(int(slabs.size()), target);
        EXPECT_LE(int(slabs.size()), 4 * target); // halos: about 1.5 to 2.2 times the target
        // Evenly spread points: between the target and twice the target.
        ViewPoints u = randomCloud(100000, 9, false);
        const std::size_t uniformSlabs = sliceSlabs(u, params).size();
        EXPECT_GE(int(uniformSlabs), target);
        EXPECT_LE(int(uniformSlabs), 2 * target);
    }
    // A coarse level of 50 points: the limit is clamped to 16, not 1 point per slab.
    EXPECT_EQ(effectiveMaxPointsPerSlab({16, 20, 40}, 50), 16u);
}

TEST(SlabSlicer, EmptyInputGivesNoSlabs) {
    ViewPoints p;
    const std::vector<Slab> slabs = sliceSlabs(p, {});
    EXPECT_TRUE(slabs.empty());
    EXPECT_TRUE(isValid(p, slabs));
    EXPECT_TRUE(sliceSlabs(p, {}, -1.0, 1.0).empty());
}

TEST(SlabSlicer, SinglePoint) {
    ViewPoints p = fromZ({-3.5f});
    const std::vector<Slab> slabs = sliceSlabs(p, {16, 30, std::nullopt});
    ASSERT_EQ(slabs.size(), 1u);
    EXPECT_EQ(slabs[0].size(), 1u);
    EXPECT_EQ(slabs[0].zFar, -3.5);
    EXPECT_EQ(slabs[0].zNear, -3.5);
    EXPECT_EQ(slabs[0].thickness, 0.0);
    EXPECT_TRUE(isValid(p, slabs, {16, 30, std::nullopt}));
}

TEST(SlabSlicer, DuplicatesAllEqualZCannotSplit) {
    ViewPoints p = fromZ(std::vector<float>(5000, 2.25f));
    const SlicingParameters params{16, 30, std::nullopt};
    const std::vector<Slab> slabs = sliceSlabs(p, params);
    ASSERT_EQ(slabs.size(), 1u);
    EXPECT_EQ(slabs[0].size(), 5000u);
    EXPECT_EQ(slabs[0].depth, 0);
    EXPECT_TRUE(isValid(p, slabs, params));
}

TEST(SlabSlicer, MaxDepthZeroGivesOneSlab) {
    ViewPoints p = randomCloud(10000, 4, false);
    const SlicingParameters params{16, 0, std::nullopt};
    const std::vector<Slab> slabs = sliceSlabs(p, params);
    ASSERT_EQ(slabs.size(), 1u);
    EXPECT_EQ(slabs[0].size(), 10000u);
    EXPECT_EQ(slabs[0].thickness, slabs[0].zNear - slabs[0].zFar);
    EXPECT_GT(slabs[0].thickness, 0.9);
    EXPECT_TRUE(isValid(p, slabs, params));
}

TEST(SlabSlicer, MaxDepthStopsADenseCluster) {
    // 1000 duplicates at 0 and one point at 1: the cluster's slab halves until the depth limit, leaving an
    // empty slab at every level.
    std::vector<float> z(1000, 0.0f);
    z.push_back(1.0f);
    ViewPoints p = fromZ(z);
    const SlicingParameters params{16, 6, std::nullopt};
    const std::vector<Slab> slabs = sliceSlabs(p, params);
    ASSERT_EQ(slabs.size(), 7u);
    EXPECT_EQ(slabs[0].size(), 1000u);
    EXPECT_EQ(slabs[0].depth, 6);
    EXPECT_EQ(slabs[0].thickness, 1.0 / 64.0);
    EXPECT_EQ(slabs.back().size(), 1u);
    for (std::size_t k = 1; k + 1 < slabs.size(); ++k)
        EXPECT_TRUE(slabs[k].empty());
    EXPECT_TRUE(isValid(p, slabs, params));
}

TEST(SlabSlicer, ExplicitRangeCoversTheBox) {
    ViewPoints p = randomCloud(3000, 2, false); // z in [0, 1)
    const SlicingParameters params{100, 20, std::nullopt};
    const std::vector<Slab> slabs = sliceSlabs(p, params, -1.0, 3.0);
    EXPECT_EQ(slabs.front().zFar, -1.0);
    EXPECT_EQ(slabs.back().zNear, 3.0);
    EXPECT_TRUE(slabs.front().empty());
    EXPECT_TRUE(isValid(p, slabs, params));
    EXPECT_THROW(sliceSlabs(p, params, 0.5, 3.0), RangeError); // points outside
    EXPECT_THROW(sliceSlabs(p, params, 3.0, -1.0), RangeError);
    EXPECT_THROW(sliceSlabs(p, params, -1.0, std::numeric_limits<double>::infinity()), RangeError);
}

TEST(SlabSlicer, SplitInAnyOrderEqualsSliceSlabs) {
    // What a pool of workers does: split slabs in breadth-first order instead of depth-first.
    const SlicingParameters params{64, 20, std::nullopt};
    ViewPoints a = randomCloud(30000, 8, true);
    ViewPoints b = a;
    const std::vector<Slab> serial = sliceSlabs(a, params);
    std::deque<Slab> queue{rootSlab(b)};
    std::vector<Slab> leaves;
    while (!queue.empty()) {
        const Slab s = queue.front();
        queue.pop_front();
        if (!needsSplit(s, 64, 20)) {
            leaves.push_back(s);
            continue;
        }
        const auto [back, front] = splitSlab(b, s);
        queue.push_back(back);
        queue.push_back(front);
    }
    // Back to front; empty slabs share their begin with a neighbour, so order by z.
    std::sort(leaves.begin(), leaves.end(), [](const Slab& l, const Slab& r) { return l.zFar < r.zFar; });
    ASSERT_EQ(leaves.size(), serial.size());
    for (std::size_t k = 0; k < leaves.size(); ++k) {
        EXPECT_EQ(leaves[k].begin, serial[k].begin);
        EXPECT_EQ(leaves[k].end, serial[k].end);
        EXPECT_EQ(leaves[k].zFar, serial[k].zFar);
        EXPECT_EQ(leaves[k].depth, serial[k].depth);
    }
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.z, b.z);
}

TEST(SlabSlicer, IsValidDetectsBrokenSlicings) {
    ViewPoints p = randomCloud(5000, 3, false);
    const SlicingParameters params{100, 20, std::nullopt};
    const std::vector<Slab> slabs = sliceSlabs(p, params);
    ASSERT_TRUE(isValid(p, slabs, params));
    ASSERT_GT(slabs.size(), 4u);

    std::vector<Slab> broken = slabs;
    broken.pop_back(); // points left without a slab
    EXPECT_FALSE(isValid(p, broken));
    broken = slabs;
    std::swap(broken[1], broken[2]); // not back to front
    EXPECT_FALSE(isValid(p, broken));
    broken = slabs;
    broken[2].zNear = 0.5 * (broken[2].zNear + broken[2].zFar); // a gap in z
    EXPECT_FALSE(isValid(p, broken));
    ViewPoints q = p;
    q.swapPoints(slabs[0].begin, slabs[3].begin); // a point outside its slab's range
    EXPECT_FALSE(isValid(q, slabs));
    q = p;
    q.value.pop_back(); // arrays of different sizes
    EXPECT_FALSE(isValid(q, slabs));
    // Valid halvings, but the stop rule of other parameters.
    EXPECT_TRUE(isValid(p, slabs));
    EXPECT_FALSE(isValid(p, slabs, {50, 20, std::nullopt}));   // should have split further
    EXPECT_FALSE(isValid(p, slabs, {1000, 20, std::nullopt})); // split too much
    EXPECT_FALSE(isValid(p, slabs, {100, 1, std::nullopt}));   // beyond the depth limit
    EXPECT_FALSE(isValid(p, {}));
}

TEST(SlabSlicer, ParametersOutOfRangeThrow) {
    ViewPoints p = randomCloud(100, 1, false);
    auto expectRangeError = [&](const SlicingParameters& params, const char* range) {
        try {
            sliceSlabs(p, params);
            ADD_FAILURE() << "no throw for " << range;
        } catch (const RangeError& e) {
            EXPECT_NE(std::string(e.what()).find(range), std::string::npos) << e.what();
        }
    };
    expectRangeError({15, 20, std::nullopt}, "[16, 10^7]");
    expectRangeError({0, 20, std::nullopt}, "[16, 10^7]");
    expectRangeError({10'000'001, 20, std::nullopt}, "[16, 10^7]");
    expectRangeError({100, -1, std::nullopt}, "[0, 30]");
    expectRangeError({100, 31, std::nullopt}, "[0, 30]");
    expectRangeError({100, 20, 0}, "[1, 10^6]");
    expectRangeError({100, 20, 1'000'001}, "[1, 10^6]");
    EXPECT_NO_THROW(sliceSlabs(p, {16, 0, 1}));
    EXPECT_NO_THROW(sliceSlabs(p, {10'000'000, 30, 1'000'000}));
    ViewPoints empty;
    EXPECT_THROW(sliceSlabs(empty, {15, 20, std::nullopt}), RangeError); // validated even without points
}

// --- weighted stop rule (issue 9: slabs sized by the transfer function) -----------------------------------

TEST(WeightedSlabSlicer, UnitWeightsReproduceTheCountRule) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
        for (bool clustered : {false, true}) {
            for (const SlicingParameters& params :
                 {SlicingParameters{16, 12, std::nullopt}, SlicingParameters{700, 20, std::nullopt},
                  SlicingParameters{16, 20, 25}, SlicingParameters{16, 30, 7}, SlicingParameters{16, 20, 1000}}) {
                SCOPED_TRACE(::testing::Message() << "seed " << seed << " clustered " << clustered << " max "
                                                  << params.maxPointsPerSlab << " target "
                                                  << params.targetSlabCount.value_or(0));
                ViewPoints a = randomCloud(15000 + 777 * seed, seed, clustered);
                ViewPoints b = a;
                const std::vector<float> ones(a.size(), 1.0f);
                const std::vector<Slab> plain = sliceSlabs(a, params);
                const std::vector<Slab> weighted = sliceSlabs(b, params, ones);
                ASSERT_EQ(plain.size(), weighted.size());
                for (std::size_t k = 0; k < plain.size(); ++k) {
                    EXPECT_EQ(plain[k].begin, weighted[k].begin);
                    EXPECT_EQ(plain[k].end, weighted[k].end);
                    EXPECT_EQ(plain[k].zFar, weighted[k].zFar);
                    EXPECT_EQ(plain[k].zNear, weighted[k].zNear);
                    EXPECT_EQ(plain[k].depth, weighted[k].depth);
                }
                EXPECT_EQ(a.index, b.index); // the same partitions, so the same permutation
                EXPECT_TRUE(isValid(b, weighted, params, ones));
                EXPECT_TRUE(isValid(b, weighted, params));
                EXPECT_EQ(effectiveMaxWeightPerSlab(params, double(a.size())),
                          double(effectiveMaxPointsPerSlab(params, a.size())));
            }
        }
    }
}

TEST(WeightedSlabSlicer, RandomWeightsKeepTheInvariants) {
    for (std::uint32_t seed = 1; seed <= 5; ++seed) {
        for (bool clustered : {false, true}) {
            SCOPED_TRACE(::testing::Message() << "seed " << seed << " clustered " << clustered);
            ViewPoints p = randomCloud(20000, seed, clustered);
            std::mt19937 rng(seed + 100);
            std::vector<float> weights(p.size());
            for (float& w : weights)
                w = rng() % 4 == 0 ? 0.0f : 3.0f * unit(rng); // a quarter weightless, the rest in [0, 3)
            const std::vector<PointTuple> before = tuples(p);
            const SlicingParameters params{16, 20, 25};
            const std::vector<Slab> slabs = sliceSlabs(p, params, weights);
            EXPECT_TRUE(isValid(p, slabs, params, weights));
            EXPECT_TRUE(isValid(p, slabs));
            EXPECT_EQ(tuples(p), before);
            double total = 0.0;
            const double limit = effectiveMaxWeightPerSlab(params, slabWeight(p, rootSlab(p), weights));
            for (const Slab& s : slabs) {
                const double w = slabWeight(p, s, weights);
                EXPECT_FALSE(needsSplit(s, w, limit, params.maxDepth));
                total += w;
            }
            EXPECT_EQ(total, slabWeight(p, rootSlab(p), weights)); // fixed point: exact in any order
            EXPECT_GE(slabs.size(), 25u);
            // The count rule's slicing breaks the weighted rule (different limits), and vice versa.
            ViewPoints q = randomCloud(20000, seed, clustered);
            const std::vector<Slab> plain = sliceSlabs(q, params);
            if (plain.size() != slabs.size()) {
                EXPECT_FALSE(isValid(q, plain, params, weights));
            }
        }
    }
}

TEST(WeightedSlabSlicer, WeightlessRegionsAreNotSplit) {
    // Points uniform in z in [0, 1); only those with z >= 0.75 weigh anything.
    ViewPoints p = randomCloud(40000, 3, false);
    std::vector<float> weights(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
        weights[p.index[i]] = p.z[i] >= 0.75f ? 1.0f : 0.0f;
    const SlicingParameters params{16, 20, 25};
    const std::vector<Slab> slabs = sliceSlabs(p, params, 0.0, 1.0, weights);
    ASSERT_TRUE(isValid(p, slabs, params, weights));
    // The back three quarters are two slabs ([0, 0.5) and [0.5, 0.75)), all others lie in the weighted part.
    ASSERT_GE(slabs.size(), 3u);
    EXPECT_EQ(slabs[0].zNear, 0.5);
    EXPECT_EQ(slabs[1].zFar, 0.5);
    EXPECT_EQ(slabs[1].zNear, 0.75);
    for (std::size_t k = 2; k < slabs.size(); ++k)
        EXPECT_GE(slabs[k].zFar, 0.75);
    // About the target in the weighted quarter: thin slabs there.
    EXPECT_GE(slabs.size() - 2, 25u);
    EXPECT_LE(slabs.size() - 2, 50u);
    // All weights zero: one slab, whatever the point count.
    ViewPoints q = randomCloud(40000, 4, true);
    const std::vector<float> zeros(q.size(), 0.0f);
    const std::vector<Slab> one = sliceSlabs(q, params, zeros);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_TRUE(isValid(q, one, params, zeros));
}

TEST(WeightedSlabSlicer, DegenerateInputs) {
    const SlicingParameters params{16, 20, 25};
    ViewPoints empty;
    EXPECT_TRUE(sliceSlabs(empty, params, std::span<const float>{}).empty());
    ViewPoints single = fromZ({0.5f});
    const std::vector<float> heavy{1000.0f};
    const std::vector<Slab> s = sliceSlabs(single, params, heavy);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_TRUE(isValid(single, s, params, heavy));
    // Heavy duplicates in z cannot be halved.
    ViewPoints dup = fromZ(std::vector<float>(100, 2.0f));
    const std::vector<float> w(100, 50.0f);
    EXPECT_EQ(sliceSlabs(dup, params, w).size(), 1u);
}

TEST(WeightedSlabSlicer, BadWeightsThrow) {
    ViewPoints p = randomCloud(100, 1, false);
    const SlicingParameters params{16, 20, 25};
    std::vector<float> shortWeights(99, 1.0f);
    EXPECT_THROW(sliceSlabs(p, params, shortWeights), RangeError);
    std::vector<float> w(100, 1.0f);
    w[7] = -1.0f;
    EXPECT_THROW(sliceSlabs(p, params, w), RangeError);
    w[7] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(sliceSlabs(p, params, w), RangeError);
    w[7] = 2e6f;
    EXPECT_THROW(sliceSlabs(p, params, w), RangeError);
    w[7] = 1.0f;
    EXPECT_THROW(sliceSlabs(p, {15, 20, std::nullopt}, w), RangeError);
    EXPECT_THROW(sliceSlabs(p, params, 1.0, 0.0, w), RangeError);
    EXPECT_FALSE(isValid(p, sliceSlabs(p, params, w), params, shortWeights));
}

TEST(OpacityWeights, FollowTheOpacityWithMeanOne) {
    // Opaque only in a narrow band around t = 0.5 of [0, 100].
    TransferFunction tf = TransferFunction::ramp(0.0, 100.0, 1.0);
    tf.opacities = {{0.0, 0.0}, {0.45, 0.0}, {0.5, 1.0}, {0.55, 0.0}, {1.0, 0.0}};
    const TransferTable table(tf);
    std::vector<float> values;
    for (int i = 0; i <= 100; ++i)
        values.push_back(float(i));
    values.push_back(std::numeric_limits<float>::quiet_NaN());
    OpacityWeighting none;
    none.window = 0.0;
    const std::vector<float> w = opacityWeights(values, table, none);
    ASSERT_EQ(w.size(), values.size());
    double sum = 0.0;
    for (float x : w)
        sum += x;
    EXPECT_NEAR(sum / double(w.size()), 1.0, 1e-3);
    EXPECT_EQ(w[10], 0.0f);  // transparent
    EXPECT_EQ(w[90], 0.0f);
    EXPECT_EQ(w.back(), 0.0f); // NaN
    EXPECT_GT(w[50], w[48]);   // the peak weighs most
    EXPECT_GT(w[48], 0.0f);
    // A window: the points just outside the band weigh as much as the band's peak.
    OpacityWeighting wide;
    wide.window = 0.1;
    const std::vector<float> ww = opacityWeights(values, table, wide);
    EXPECT_EQ(ww[41], ww[50]);
    EXPECT_EQ(ww[10], 0.0f);
    // A floor: transparent points weigh floor / (peak weight) of the peak.
    OpacityWeighting floored;
    floored.window = 0.0;
    floored.floor = 0.25;
    const std::vector<float> wf = opacityWeights(values, table, floored);
    EXPECT_NEAR(wf[10] / wf[50], 0.25, 1e-3);
    // Floor 1: every point weighs 1 (the count rule).
    floored.floor = 1.0;
    for (float x : opacityWeights(values, table, floored))
        EXPECT_EQ(x, 1.0f);
    // Nothing visible: weights of 1.
    tf.opacities = {{0.0, 0.0}, {1.0, 0.0}};
    for (float x : opacityWeights(values, TransferTable(tf)))
        EXPECT_EQ(x, 1.0f);
    floored.floor = 1.5;
    EXPECT_THROW(opacityWeights(values, table, floored), RangeError);
    none.window = 0.6;
    EXPECT_THROW(opacityWeights(values, table, none), RangeError);
}

TEST(OpacityWeights, HalosSlabsMoveToTheOpaqueValues) {
    DemoOptions options;
    options.points = 50000;
    const Volume halos = generateDemoScene(options);
    const Field& density = halos.fields[0];
    TransferFunction tf = TransferFunction::ramp(density.stats.min, density.stats.max, 1.0);
    const TransferTable table(tf);
    const std::vector<float> weights = opacityWeights(density.values, table);
    ViewPoints p;
    transformToView(halos, density, Camera::isometric(halos.bounds()), p);
    const SlicingParameters params{16, 20, 25};
    const std::vector<Slab> slabs = sliceSlabs(p, params, weights);
    EXPECT_TRUE(isValid(p, slabs, params, weights));
    EXPECT_GE(slabs.size(), 10u);
    EXPECT_LE(slabs.size(), 200u);
}

} // namespace
} // namespace slabcast
