// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>

namespace slabcast {
namespace {

using test::scratchDir;

Adjacency graphFromEdges(std::size_t n, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges) {
    std::vector<std::vector<std::uint32_t>> rows(n);
    for (auto [a, b] : edges) {
        rows[a].push_back(b);
        rows[b].push_back(a);
    }
    Adjacency g;
    g.offsets = {0};
    for (auto& r : rows) {
        std::sort(r.begin(), r.end());
        r.erase(std::unique(r.begin(), r.end()), r.end());
        g.neighbours.insert(g.neighbours.end(), r.begin(), r.end());
        g.offsets.push_back(std::uint32_t(g.neighbours.size()));
    }
    return g;
}

std::shared_ptr<const Volume> demo(std::size_t n, std::uint32_t seed = 2) {
    DemoOptions d;
    d.points = n;
    d.seed = seed;
    return std::make_shared<const Volume>(generateDemoScene(d));
}

TEST(MaximalIndependentSet, PathStarAndDisconnectedParts) {
    // A path 0-1-2-3-4: the BFS from 0 picks 0, 2, 4.
    const Adjacency path = graphFromEdges(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}});
    EXPECT_EQ(maximalIndependentSet(path), (std::vector<std::uint32_t>{0, 2, 4}));
    // A star: the centre 0 is taken first and excludes every leaf.
    const Adjacency star = graphFromEdges(6, {{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 5}});
    EXPECT_EQ(maximalIndependentSet(star), (std::vector<std::uint32_t>{0}));
    // Two components and an isolated point: every part is visited.
    const Adjacency parts = graphFromEdges(7, {{0, 1}, {2, 3}, {3, 4}, {5, 4}});
    const auto s = maximalIndependentSet(parts);
    EXPECT_TRUE(isIndependent(parts, s));
    EXPECT_TRUE(isMaximal(parts, s));
    EXPECT_TRUE(std::binary_search(s.begin(), s.end(), 6u)); // the isolated point
    EXPECT_TRUE(maximalIndependentSet(graphFromEdges(0, {})).empty());
    // The checks can fail.
    EXPECT_FALSE(isIndependent(path, std::vector<std::uint32_t>{0, 1}));
    EXPECT_FALSE(isMaximal(path, std::vector<std::uint32_t>{0, 4}));
}

TEST(MaximalIndependentSet, RandomGraphsAndDelaunayGraphs) {
    std::mt19937 rng(5);
    for (int trial = 0; trial < 20; ++trial) {
        const std::size_t n = 50 + rng() % 200;
        std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
        const std::size_t m = rng() % (4 * n);
        for (std::size_t e = 0; e < m; ++e) {
            const auto a = std::uint32_t(rng() % n), b = std::uint32_t(rng() % n);
            if (a != b) edges.emplace_back(a, b);
        }
        const Adjacency g = graphFromEdges(n, edges);
        const auto s = maximalIndependentSet(g);
        EXPECT_TRUE(isIndependent(g, s));
        EXPECT_TRUE(isMaximal(g, s));
    }
    const auto v = demo(5000);
    const Adjacency g = delaunayAdjacency(v->positions);
    const auto s = maximalIndependentSet(g);
    EXPECT_TRUE(isIndependent(g, s));
    EXPECT_TRUE(isMaximal(g, s));
    const double ratio = double(v->pointCount()) / double(s.size());
    EXPECT_GT(ratio, 4.0);
    EXPECT_LT(ratio, 12.0);
}

// Every level is a maximal independent set of the finer level's Delaunay graph, built over the finer
// level's points in ascending input order as the builder does.
TEST(Hierarchy, LevelsAreIndependentMaximalPrefixes) {
    const auto v = demo(20000);
    HierarchyOptions o;
    o.minPoints = 100;
    const Hierarchy h = buildHierarchy(*v, o);
    ASSERT_TRUE(h.isValid());
    ASSERT_GE(h.levelCount(), 3u);
    EXPECT_EQ(h.levelCounts[0], v->pointCount() - h.duplicatesMerged);
    EXPECT_LE(h.levelCounts.back(), 100u);
    for (std::size_t k = 0; k + 1 < h.levelCount(); ++k) {
        std::vector<std::uint32_t> fine(h.inputIndex.begin(), h.inputIndex.begin() + std::ptrdiff_t(h.levelCounts[k]));
        std::vector<std::uint32_t> coarse(h.inputIndex.begin(),
                                          h.inputIndex.begin() + std::ptrdiff_t(h.levelCounts[k + 1]));
        std::sort(fine.begin(), fine.end());
        std::sort(coarse.begin(), coarse.end());
        ASSERT_TRUE(std::includes(fine.begin(), fine.end(), coarse.begin(), coarse.end())) << "a chain of subsets";
        std::vector<glm::vec3> points;
        for (std::uint32_t i : fine)
            points.push_back(v->positions[i]);
        const Adjacency g = delaunayAdjacency(points);
        std::vector<std::uint32_t> selected; // coarse as indices into fine
        for (std::uint32_t i : coarse)
            selected.push_back(std::uint32_t(std::lower_bound(fine.begin(), fine.end(), i) - fine.begin()));
        EXPECT_TRUE(isIndependent(g, selected)) << "level " << k + 1;
        EXPECT_TRUE(isMaximal(g, selected)) << "level " << k + 1;
        EXPECT_GT(h.reports[k + 1].ratio, 4.0);
    }
    // Levels carry every field, the data's origin and bounds.
    for (const auto& level : h.levels) {
        EXPECT_EQ(level->fields.size(), v->fields.size());
        EXPECT_EQ(level->origin, v->origin);
        EXPECT_EQ(level->bounds().min, v->bounds().min);
    }
    // Each point keeps its values.
    const Volume& finest = *h.levels[0];
    for (std::size_t i = 0; i < finest.pointCount(); i += 97) {
        EXPECT_EQ(finest.positions[i], v->positions[h.inputIndex[i]]);
        EXPECT_EQ(finest.fields[1].values[i], v->fields[1].values[h.inputIndex[i]]);
    }
}

TEST(Hierarchy, DeterministicAndMergesDuplicates) {
    const auto v = demo(8000);
    Volume withDuplicates = v->gather([&] {
        std::vector<std::uint32_t> idx(v->pointCount());
        std::iota(idx.begin(), idx.end(), 0u);
        idx.insert(idx.end(), {5, 17, 17, 4000});
        return idx;
    }());
    withDuplicates.finalize(false);
    HierarchyOptions o;
    o.minPoints = 200;
    const Hierarchy a = buildHierarchy(withDuplicates, o);
    const Hierarchy b = buildHierarchy(withDuplicates, o);
    EXPECT_EQ(a.duplicatesMerged, 4u);
    EXPECT_EQ(a.levelCounts, b.levelCounts);
    EXPECT_EQ(a.inputIndex, b.inputIndex);
    EXPECT_EQ(a.levelCounts[0], v->pointCount());
}

TEST(Hierarchy, DegenerateInputs) {
    const auto make = [](std::vector<glm::dvec3> points) {
        Volume v;
        v.setPositions(points);
        v.addField("f", std::vector<float>(points.size(), 2.0f));
        v.finalize(false);
        return v;
    };
    HierarchyOptions o;
    o.minPoints = 4;
    EXPECT_EQ(buildHierarchy(make({{1, 2, 3}}), o).levelCount(), 1u);
    std::vector<glm::dvec3> plane;
    for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 40; ++j)
            plane.push_back({i, j, 0.0});
    const Hierarchy flat = buildHierarchy(make(plane), o);
    EXPECT_GT(flat.levelCount(), 1u) << "coplanar points decimate on their 2D graph";
    EXPECT_TRUE(flat.isValid());
    EXPECT_EQ(buildHierarchy(make(std::vector<glm::dvec3>(50, glm::dvec3(1.0))), o).levelCounts[0], 1u);
    o.minPoints = 2;
    EXPECT_THROW(buildHierarchy(make({{1, 2, 3}}), o), RangeError);
    std::stop_source stop;
    stop.request_stop();
    HierarchyOptions cancelled;
    cancelled.minPoints = 4;
    cancelled.stop = stop.get_token();
    EXPECT_THROW(buildHierarchy(make(plane), cancelled), Error);
}

Hierarchy smallHierarchy() {
    const auto v = demo(6000, 9);
    HierarchyOptions o;
    o.minPoints = 50;
    return buildHierarchy(*v, o);
}

void expectSameLevels(const Hierarchy& a, const Hierarchy& b, std::size_t levels) {
    ASSERT_GE(a.levelCount(), levels);
    ASSERT_EQ(b.levelCount(), levels);
    for (std::size_t i = 0; i < levels; ++i) {
        // b may hold only the coarsest `levels`: compare from the coarse end.
        const Volume& x = *a.levels[a.levelCount() - 1 - i];
        const Volume& y = *b.levels[levels - 1 - i];
        ASSERT_EQ(x.pointCount(), y.pointCount());
        EXPECT_EQ(0, std::memcmp(x.positions.data(), y.positions.data(), x.pointCount() * sizeof(glm::vec3)));
        ASSERT_EQ(x.fields.size(), y.fields.size());
        for (std::size_t f = 0; f < x.fields.size(); ++f) {
            EXPECT_EQ(x.fields[f].name, y.fields[f].name);
            EXPECT_EQ(x.fields[f].array, y.fields[f].array);
            EXPECT_EQ(0, std::memcmp(x.fields[f].values.data(), y.fields[f].values.data(), x.pointCount() * 4));
        }
        EXPECT_EQ(x.origin, y.origin);
        EXPECT_EQ(x.bounds().max, y.bounds().max);
    }
}

TEST(HierarchyFile, RoundTripsEveryLevelAndField) {
    const Hierarchy h = smallHierarchy();
    const std::filesystem::path path = scratchDir() / "h.slabh";
    writeHierarchy(path, h, {"halos.vtu", 1234, 0xdeadbeef});
    EXPECT_TRUE(looksLikeHierarchy(path));
    std::vector<std::size_t> seen;
    const Hierarchy back = readHierarchy(path, [&](std::size_t b, const std::shared_ptr<const Volume>& level) {
        seen.push_back(b);
        EXPECT_EQ(level->pointCount(), h.levelCounts[h.levelCount() - 1 - b]);
    });
    EXPECT_TRUE(back.warnings.empty());
    EXPECT_EQ(seen.size(), h.levelCount());
    expectSameLevels(h, back, h.levelCount());
    EXPECT_EQ(back.duplicatesMerged, h.duplicatesMerged);
    // Byte by byte streaming gives the same.
    const std::string bytes = hierarchyBytes(h, {"halos.vtu", 1234, 0xdeadbeef});
    HierarchyStreamReader reader("stream", bytes.size());
    std::size_t completed = 0;
    for (char c : bytes) {
        const std::byte b{static_cast<unsigned char>(c)};
        completed += reader.feed({&b, 1});
    }
    EXPECT_EQ(completed, h.levelCount());
    EXPECT_EQ(reader.finish(), "");
    EXPECT_EQ(reader.header().sourceName, "halos.vtu");
    EXPECT_EQ(reader.header().sourceCrc32, 0xdeadbeefu);
    EXPECT_EQ(reader.header().fields[1].name, "temperature");
    EXPECT_EQ(reader.header().totalBytes(), bytes.size());
    expectSameLevels(h, reader.hierarchy(), h.levelCount());
}

TEST(HierarchyFile, TruncationKeepsTheCompleteLevels) {
    const Hierarchy h = smallHierarchy();
    const std::string bytes = hierarchyBytes(h, {});
    HierarchyStreamReader probe("probe");
    probe.feed({reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()});
    const HierarchyHeader header = probe.header();
    // Block boundaries, and the middle of every block.
    std::vector<std::uint64_t> ends{header.headerBytes};
    for (std::size_t b = 0; b < header.levelCount(); ++b)
        ends.push_back(ends.back() + header.blockBytes(b));
    for (std::size_t b = 0; b + 1 < ends.size(); ++b) {
        for (const std::uint64_t cut : {ends[b], (ends[b] + ends[b + 1]) / 2, ends[b + 1] - 1}) {
            HierarchyStreamReader r("cut.slabh", cut);
            r.feed({reinterpret_cast<const std::byte*>(bytes.data()), cut});
            EXPECT_EQ(r.levelsComplete(), b);
            if (b == 0) {
                EXPECT_THROW(r.finish(), IoError) << "no level to show";
                continue;
            }
            const std::string warning = r.finish();
            EXPECT_NE(warning.find("truncated"), std::string::npos);
            EXPECT_NE(warning.find("0 (the finest)"), std::string::npos) << warning;
            expectSameLevels(h, r.hierarchy(), b);
        }
    }
    const std::filesystem::path path = scratchDir() / "cut.slabh";
    test::writeFile(path, std::string_view(bytes).substr(0, ends[2] + 10));
    const Hierarchy partial = readHierarchy(path);
    EXPECT_EQ(partial.levelCount(), 2u);
    ASSERT_EQ(partial.warnings.size(), 1u);
    HierarchyStreamReader header10("h");
    header10.feed({reinterpret_cast<const std::byte*>(bytes.data()), 10});
    EXPECT_THROW(header10.finish(), IoError);
}

std::string errorOf(const std::string& bytes) {
    try {
        HierarchyStreamReader r("bad.slabh", bytes.size());
        r.feed({reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()});
        r.finish();
    } catch (const IoError& e) {
        return e.what();
    }
    return {};
}

TEST(HierarchyFile, CorruptionIsNamed) {
    const Hierarchy h = smallHierarchy();
    const std::string good = hierarchyBytes(h, {});
    HierarchyStreamReader probe("probe");
    probe.feed({reinterpret_cast<const std::byte*>(good.data()), good.size()});
    const std::uint64_t headerBytes = probe.header().headerBytes;

    std::string bad = good;
    bad[0] = 'X';
    EXPECT_NE(errorOf(bad).find("wrong magic"), std::string::npos);
    bad = good;
    bad[8] = 2; // version 2
    EXPECT_NE(errorOf(bad).find("newer than this Slabcast reads"), std::string::npos);
    bad = good;
    bad[40] ^= 1; // inside the header
    EXPECT_NE(errorOf(bad).find("header checksum"), std::string::npos);
    bad = good;
    bad[headerBytes + 30] ^= 1; // inside block 0
    EXPECT_NE(errorOf(bad).find("block 0"), std::string::npos);
    EXPECT_NE(errorOf(bad).find("checksum"), std::string::npos);
    bad = good;
    bad.back() ^= 1; // the last block's CRC
    EXPECT_NE(errorOf(bad).find("level 0 (the finest): checksum"), std::string::npos) << errorOf(bad);
    EXPECT_NE(errorOf(good + "x").find("after the last block"), std::string::npos);
    EXPECT_NE(errorOf(bad).find("bad.slabh: at byte"), std::string::npos);
    // A header that claims absurd sizes is refused before anything is allocated.
    bad = good;
    const std::uint64_t huge = std::uint64_t(1) << 40;
    std::memcpy(bad.data() + 16, &huge, 8);
    EXPECT_NE(errorOf(bad).find("header size"), std::string::npos);
    EXPECT_THROW(readHierarchy("/nonexistent.slabh"), IoError);
}

} // namespace
} // namespace slabcast

namespace slabcast {
namespace {

// CGAL's parallel insertion gives the same Delaunay graph for points in general position (random points),
// so the same hierarchy, file for file.
TEST(Hierarchy, ParallelDelaunayGivesTheSameHierarchyOnRandomPoints) {
    DemoOptions d;
    d.points = 150000; // above the 100,000 points where the parallel path starts
    const Volume v = generateDemoScene(d);
    HierarchyOptions serial, parallel;
    parallel.threads = 2;
    const Hierarchy a = buildHierarchy(v, serial), b = buildHierarchy(v, parallel);
    EXPECT_EQ(a.levelCounts, b.levelCounts);
    EXPECT_EQ(a.inputIndex, b.inputIndex);
    HierarchyOptions bad;
    bad.threads = -1;
    EXPECT_THROW(bad.validate(), RangeError);
}

} // namespace
} // namespace slabcast
