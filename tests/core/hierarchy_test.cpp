// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "hierarchy_v1.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <span>
#include <string_view>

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
    // Block boundaries, and the middle of every block (the level blocks start after the boundary surface).
    std::vector<std::uint64_t> ends{header.blockOffset(0)};
    for (std::size_t b = 0; b < header.levelCount(); ++b)
        ends.push_back(ends.back() + header.blockBytes(b));
    ASSERT_EQ(ends.back(), bytes.size());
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
    // Cut inside the boundary surface, which comes before the first level: nothing to show.
    ASSERT_GT(header.boundaryBytes, 1000u);
    for (const std::uint64_t cut :
         {header.headerBytes, header.headerBytes + 40, header.headerBytes + 76, header.blockOffset(0) - 1}) {
        HierarchyStreamReader r("cut.slabh");
        r.feed({reinterpret_cast<const std::byte*>(bytes.data()), cut});
        EXPECT_FALSE(r.hasBoundary());
        try {
            r.finish();
            ADD_FAILURE() << "finished without a level, cut at " << cut;
        } catch (const IoError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find("the file ends inside the boundary-surface block, before the first level"),
                      std::string::npos)
                << m;
        }
        // With the file's size known, the surface's counts already say that it cannot be complete.
        if (cut >= header.headerBytes + 72) {
            HierarchyStreamReader sized("cut.slabh", cut);
            try {
                sized.feed({reinterpret_cast<const std::byte*>(bytes.data()), cut});
                ADD_FAILURE() << "accepted a surface longer than the file, cut at " << cut;
            } catch (const IoError& e) {
                EXPECT_NE(std::string(e.what()).find("cut.slabh: at byte " +
                                                     std::to_string(header.headerBytes + 32) +
                                                     ": boundary surface of "),
                          std::string::npos)
                    << e.what();
            }
        }
    }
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
    const std::uint64_t firstBlock = probe.header().blockOffset(0);

    std::string bad = good;
    bad[0] = 'X';
    EXPECT_NE(errorOf(bad).find("wrong magic"), std::string::npos);
    bad = good;
    bad[8] = 3; // version 3
    EXPECT_NE(errorOf(bad).find("format version 3 is newer than this Slabcast reads (2)"), std::string::npos)
        << errorOf(bad);
    bad = good;
    bad[40] ^= 1; // inside the header
    EXPECT_NE(errorOf(bad).find("header checksum"), std::string::npos);
    bad = good;
    bad[firstBlock + 30] ^= 1; // inside block 0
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

// Format version 2 (issue 17): the data's boundary surface, between the header and the first level.

using test::asBytes;
using test::headerOf;
using test::resealCrc;
using test::version1Bytes;

/// An n x n x n block of unit hexahedra with a field: a volume with cells.
Volume hexahedronBlock(int n) {
    std::vector<glm::dvec3> p;
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i)
                p.emplace_back(10.0 + i, -5.0 + j, 0.5 * k);
    Volume v;
    v.setPositions(p);
    std::vector<float> f(p.size());
    std::iota(f.begin(), f.end(), 0.0f);
    v.addField("f", std::move(f));
    const auto id = [&](int i, int j, int k) { return std::uint32_t((k * (n + 1) + j) * (n + 1) + i); };
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                v.cells.add(CellType::Hexahedron, std::array<std::uint32_t, 8>{
                                                      id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k),
                                                      id(i, j + 1, k), id(i, j, k + 1), id(i + 1, j, k + 1),
                                                      id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
    v.finalize();
    return v;
}

void expectSameSurface(const BoundarySurface& a, const BoundarySurface& b) {
    EXPECT_EQ(a.source, b.source);
    EXPECT_EQ(a.origin, b.origin);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)));
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.quadFaces, b.quadFaces);
    EXPECT_EQ(a.duplicateCells, b.duplicateCells);
    EXPECT_EQ(a.degenerateFaces, b.degenerateFaces);
}

TEST(HierarchyFile, BoundarySurfaceRoundTripsBitExact) {
    HierarchyOptions o;
    o.minPoints = 50;
    o.threads = 1;
    const Hierarchy cells = buildHierarchy(hexahedronBlock(8), o);
    const Hierarchy cloud = smallHierarchy();
    ASSERT_TRUE(cells.boundary && cloud.boundary);
    EXPECT_EQ(cells.boundary->source, BoundarySurface::Source::Cells);
    EXPECT_EQ(cells.boundary->quadFaces, 6u * 64u);
    EXPECT_EQ(cloud.boundary->source, BoundarySurface::Source::ConvexHull);
    for (const Hierarchy* h : {&cells, &cloud}) {
        ASSERT_FALSE(h->boundary->empty());
        const std::filesystem::path path = scratchDir() / "surface.slabh";
        writeHierarchy(path, *h, {"in.vtu", 0, 0});
        const Hierarchy back = readHierarchy(path);
        EXPECT_TRUE(back.warnings.empty());
        expectSameLevels(*h, back, h->levelCount());
        ASSERT_TRUE(back.boundary);
        expectSameSurface(*h->boundary, *back.boundary);
        const HierarchyHeader header = headerOf(hierarchyBytes(*h, {"in.vtu", 0, 0}));
        EXPECT_EQ(header.version, 2u);
        EXPECT_EQ(header.boundaryVertices, h->boundary->positions.size());
        EXPECT_EQ(header.boundaryTriangles, h->boundary->triangleCount());
        EXPECT_EQ(header.boundaryBytes, 76 + 12 * header.boundaryVertices + 12 * header.boundaryTriangles);
        EXPECT_EQ(header.totalBytes(), std::filesystem::file_size(path));
    }
    // No surface (a hierarchy wrapped from levels) is written as an empty one of source None, and read as
    // that.
    Hierarchy bare = cloud;
    bare.boundary.reset();
    const std::string bytes = hierarchyBytes(bare, {});
    EXPECT_EQ(headerOf(bytes).boundaryBytes, 76u);
    HierarchyStreamReader reader("bare", bytes.size());
    reader.feed(asBytes(bytes));
    EXPECT_EQ(reader.finish(), "");
    ASSERT_TRUE(reader.hasBoundary());
    EXPECT_EQ(reader.boundary()->source, BoundarySurface::Source::None);
    EXPECT_TRUE(reader.boundary()->empty());
    EXPECT_TRUE(reader.hierarchy().boundary);
    // A surface that is not one is not written.
    auto broken = std::make_shared<BoundarySurface>(*cloud.boundary);
    broken->triangles.back() = std::uint32_t(broken->positions.size());
    bare.boundary = broken;
    EXPECT_THROW(hierarchyBytes(bare, {}), Error);
}

TEST(HierarchyFile, BoundarySurfaceArrivesBeforeTheFirstLevel) {
    const Hierarchy h = smallHierarchy();
    const std::string bytes = hierarchyBytes(h, {});
    const HierarchyHeader header = headerOf(bytes);
    HierarchyStreamReader reader("stream", bytes.size());
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        reader.feed(asBytes(std::string_view(bytes).substr(i, 1)));
        const std::uint64_t fed = i + 1;
        // The header is known with the surface's counts (its total size then too), the surface when its block
        // is complete, and the first level only after that.
        EXPECT_EQ(reader.hasHeader(), fed >= header.headerBytes + 72) << fed;
        ASSERT_EQ(reader.hasBoundary(), fed >= header.blockOffset(0)) << fed;
        ASSERT_EQ(reader.levelsComplete() > 0, fed >= header.blockOffset(1)) << fed;
        if (fed == header.blockOffset(0)) {
            EXPECT_EQ(reader.levelsComplete(), 0u);
            expectSameSurface(*h.boundary, *reader.boundary());
            EXPECT_EQ(reader.header().totalBytes(), bytes.size());
        }
    }
    EXPECT_TRUE(reader.complete());
    EXPECT_EQ(reader.boundary(), reader.hierarchy().boundary);
}

TEST(HierarchyFile, Version1FileOpensWithoutASurface) {
    const Hierarchy h = smallHierarchy();
    const std::string v1 = version1Bytes(hierarchyBytes(h, {"halos.vtu", 1234, 0xdeadbeef}));
    const std::filesystem::path path = scratchDir() / "v1.slabh";
    test::writeFile(path, v1);
    EXPECT_TRUE(looksLikeHierarchy(path));
    std::size_t levels = 0;
    const Hierarchy back =
        readHierarchy(path, [&](std::size_t, const std::shared_ptr<const Volume>&) { ++levels; });
    EXPECT_EQ(levels, h.levelCount());
    EXPECT_TRUE(back.warnings.empty());
    expectSameLevels(h, back, h.levelCount());
    EXPECT_FALSE(back.boundary) << "a version-1 file has no surface";
    HierarchyStreamReader reader("v1", v1.size());
    reader.feed(asBytes(v1));
    EXPECT_EQ(reader.header().version, 1u);
    EXPECT_EQ(reader.header().boundaryBytes, 0u);
    EXPECT_EQ(reader.header().totalBytes(), v1.size());
    EXPECT_EQ(reader.header().sourceCrc32, 0xdeadbeefu);
    EXPECT_FALSE(reader.hasBoundary());
    EXPECT_FALSE(reader.boundary());
    // Truncation and trailing bytes still work as they did in version 1.
    HierarchyStreamReader cut("v1cut", v1.size() - 1);
    cut.feed(asBytes(std::string_view(v1).substr(0, v1.size() - 1)));
    EXPECT_NE(cut.finish().find("truncated"), std::string::npos);
    EXPECT_NE(errorOf(v1 + "x").find("after the last block"), std::string::npos);
}

TEST(HierarchyFile, CorruptBoundarySurfaceIsRefused) {
    const Hierarchy h = smallHierarchy();
    const std::string good = hierarchyBytes(h, {});
    const HierarchyHeader header = headerOf(good);
    const std::uint64_t at = header.headerBytes, end = header.blockOffset(0);
    const auto offset = [](std::uint64_t byte) {
        return "bad.slabh: at byte " + std::to_string(byte) + ": ";
    };

    std::string bad = good;
    bad[at + 100] ^= 1; // a vertex
    EXPECT_NE(errorOf(bad).find(offset(end - 4) + "boundary-surface block: checksum (CRC-32) fails"),
              std::string::npos)
        << errorOf(bad);
    bad = good;
    bad[at] = 'X';
    EXPECT_NE(errorOf(bad).find(offset(at) + "expected the boundary-surface block (magic SLBS)"),
              std::string::npos)
        << errorOf(bad);
    bad = good;
    bad[at + 4] = 7;
    EXPECT_NE(errorOf(bad).find(offset(at + 4) + "boundary-surface source 7 is not 0 (none), 1 (cells), 2 (convex hull), 3 (no volume) or 4"),
              std::string::npos)
        << errorOf(bad);

    // A vertex index outside the vertices, the CRC-32 resealed so that only the index is wrong.
    bad = good;
    const std::uint64_t lastIndex = end - 8;
    const auto outside = std::uint32_t(header.boundaryVertices);
    std::memcpy(bad.data() + lastIndex, &outside, 4);
    resealCrc(bad, at, end);
    EXPECT_NE(errorOf(bad).find(offset(lastIndex) + "boundary-surface triangle " +
                                std::to_string(header.boundaryTriangles - 1) + ": vertex index " +
                                std::to_string(outside) + " outside the " + std::to_string(outside) +
                                " vertices"),
              std::string::npos)
        << errorOf(bad);
    // A vertex that is not finite.
    bad = good;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(bad.data() + at + 72 + 12 * 3 + 4, &nan, 4);
    resealCrc(bad, at, end);
    EXPECT_NE(
        errorOf(bad).find(offset(at + 72 + 36) + "boundary-surface vertex 3 with a non-finite coordinate"),
        std::string::npos)
        << errorOf(bad);
    // An empty surface of source None that claims vertices.
    bad = good;
    bad[at + 4] = 0;
    EXPECT_NE(errorOf(bad).find("boundary surface of source none with"), std::string::npos) << errorOf(bad);
}

// Absurd counts are refused from the block's first 72 bytes, before anything of their size is allocated: by
// the file's size when it is known, by the memory otherwise (an HTTP reply without a Content-Length).
TEST(HierarchyFile, AbsurdBoundaryCountsAreRefusedBeforeAllocating) {
    const Hierarchy h = smallHierarchy();
    const std::string good = hierarchyBytes(h, {});
    const HierarchyHeader header = headerOf(good);
    const std::uint64_t at = header.headerBytes;
    const auto framing = [&](const std::string& bytes) { return std::string_view(bytes).substr(0, at + 72); };
    const auto refusal = [&](const std::string& bytes, std::optional<std::uint64_t> size) {
        try {
            HierarchyStreamReader r("huge.slabh", size);
            r.feed(asBytes(framing(bytes)));
        } catch (const IoError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    const std::uint64_t trillion = 1000000000000ull;
    std::string bad = good;
    std::memcpy(bad.data() + at + 32, &trillion, 8); // 10^12 vertices
    std::string m = refusal(bad, good.size());
    EXPECT_NE(m.find("huge.slabh: at byte " + std::to_string(at + 32) +
                     ": boundary surface of 1,000,000,000,000 vertices (at most 2^32 - 1"),
              std::string::npos)
        << m;
    m = refusal(bad, std::nullopt);
    EXPECT_NE(m.find("1,000,000,000,000 vertices (at most 2^32 - 1"), std::string::npos) << m;

    bad = good;
    std::memcpy(bad.data() + at + 40, &trillion, 8); // 10^12 triangles
    m = refusal(bad, good.size());
    EXPECT_NE(m.find("huge.slabh: at byte " + std::to_string(at + 32) + ": boundary surface of "),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("1,000,000,000,000 triangles needs 12000000"), std::string::npos) << m;
    EXPECT_NE(m.find("the file has " + std::to_string(good.size() - at) + " after the header"),
              std::string::npos)
        << m;
    {
        test::MemoryLimit limit(std::uint64_t{1} << 30);
        m = refusal(bad, std::nullopt);
    }
    EXPECT_NE(m.find("huge.slabh: at byte " + std::to_string(at + 32) +
                     ": not enough memory for the boundary surface ("),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("1,000,000,000,000 triangles) and " + std::to_string(h.levelCount()) + " levels"),
              std::string::npos)
        << m;
    // Both counts at 2^64 - 1: nothing overflows into a small size.
    bad = good;
    const std::uint64_t most = ~std::uint64_t{0};
    std::memcpy(bad.data() + at + 40, &most, 8);
    EXPECT_NE(refusal(bad, good.size()).find("boundary surface of "), std::string::npos);
    test::MemoryLimit limit(std::uint64_t{1} << 30);
    EXPECT_NE(refusal(bad, std::nullopt).find("not enough memory"), std::string::npos);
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
