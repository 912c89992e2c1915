// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "data/volume.h"
#include "data/volume_summary.h"
#include "test_support.h"

#include <cmath>
#include <limits>
#include <random>

using namespace slabcast;

namespace {

// A regular n^3 grid with spacing h starting at `corner`.
std::vector<glm::dvec3> grid(int n, double h, glm::dvec3 corner) {
    std::vector<glm::dvec3> p;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) p.push_back(corner + h * glm::dvec3(i, j, k));
    return p;
}

} // namespace

TEST(Volume, FarFromOriginKeepsSmallSpacing) {
    // A data set at 1e6 with spacing 1e-3: stored relative to a double origin, nothing is lost.
    Volume v;
    v.setPositions(grid(10, 1e-3, glm::dvec3(1e6, -2e6, 3e6)));
    EXPECT_NEAR(v.origin.x, 1e6 + 4.5e-3, 1e-9);
    for (std::size_t i = 1; i < 10; ++i) {
        const glm::dvec3 d = v.absolutePosition(i) - v.absolutePosition(i - 1);
        EXPECT_NEAR(d.x, 1e-3, 1e-9);
        EXPECT_NEAR(d.y, 0.0, 1e-12);
    }
    v.finalize();
    EXPECT_NEAR(v.spacing().min, 1e-3, 1e-9);
    EXPECT_NEAR(v.spacing().max, 1e-3, 1e-9);
    EXPECT_NEAR(v.bounds().min.x, 1e6, 1e-9);
    EXPECT_NEAR(v.bounds().max.z, 3e6 + 9e-3, 1e-9);
}

TEST(Volume, NaNCoordinateIsAnError) {
    Volume v;
    std::vector<glm::dvec3> p = {{0, 0, 0}, {1, std::numeric_limits<double>::quiet_NaN(), 0}};
    try {
        v.setPositions(p);
        FAIL() << "expected Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("point 1"), std::string::npos) << e.what();
    }
}

// Issue 20, defect 4: one finite but absurd coordinate (a flipped exponent bit) moved the centre half way out,
// and every other point collapsed into "duplicates" in float. It is refused, naming the point.
TEST(Volume, Issue20AbsurdCoordinateIsRefusedNamingThePoint) {
    auto p = grid(10, 0.1, glm::dvec3(0.0));
    p[417].y = 1e37;
    Volume v;
    try {
        v.setPositions(p);
        FAIL() << "accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("point 417 at (0.7, 1e+37, 0.4) lies 1e+37 from the median"),
                  std::string::npos)
            << e.what();
    }
    p[417].y = -6.9e152;
    EXPECT_THROW(v.setPositions(p), Error);
    // A span beyond float, even without a single outlier: refused.
    EXPECT_THROW(v.setPositions(std::vector<glm::dvec3>{{-1e300, 0, 0}, {0, 0, 0}, {1e300, 0, 0}}), Error);
    // Far but plausible: a far field at 10^4 body lengths around a dense body; 80,000 coincident points and a
    // few around them; a data set at 1e6 with spacing 1e-3; all these are kept.
    auto far = grid(20, 0.05, glm::dvec3(0.0));
    far.push_back({1e4, 0, 0});
    far.push_back({-1e4, 0, 0});
    EXPECT_NO_THROW(v.setPositions(far));
    std::vector<glm::dvec3> same(80000, glm::dvec3(0.5));
    same.push_back({1.5, 0.5, 0.5});
    same.push_back({0.5, 3.5, 0.5});
    EXPECT_NO_THROW(v.setPositions(same));
    same.push_back({0.5, 0.5, 1e37}); // against the few that differ: refused
    EXPECT_THROW(v.setPositions(same), Error);
    EXPECT_NO_THROW(v.setPositions(grid(10, 1e-3, glm::dvec3(1e6, -2e6, 3e6))));
}

TEST(Volume, Empty) {
    Volume v;
    v.setPositions(std::span<const glm::dvec3>{});
    v.finalize();
    EXPECT_EQ(v.pointCount(), 0u);
    EXPECT_TRUE(v.bounds().isEmpty());
    EXPECT_EQ(v.spacing().sampled, 0u);
    EXPECT_FALSE(describeVolume(v).empty());
}

TEST(Volume, VectorArrayBecomesMagnitudeAndComponents) {
    Volume v;
    v.setPositions(grid(2, 1.0, glm::dvec3(0.0)));
    std::vector<double> vel;
    for (int i = 0; i < 8; ++i) {
        vel.push_back(3.0 * i);
        vel.push_back(4.0 * i);
        vel.push_back(0.0);
    }
    v.addArray("Velocity", 3, vel);
    ASSERT_EQ(v.fields.size(), 4u);
    const Field* mag = v.findField("Velocity_Magnitude");
    ASSERT_NE(mag, nullptr);
    EXPECT_FLOAT_EQ(mag->values[2], 10.0f);
    EXPECT_EQ(mag->component, -1);
    EXPECT_EQ(mag->array, "Velocity");
    const Field* y = v.findField("Velocity_Y");
    ASSERT_NE(y, nullptr);
    EXPECT_EQ(y->component, 1);
    EXPECT_FLOAT_EQ(y->values[3], 12.0f);
    EXPECT_THROW(v.addArray("Bad", 3, std::vector<double>(5, 0.0)), Error);
    EXPECT_THROW(v.addField("Short", std::vector<float>(3, 0.0f)), Error);
}

TEST(FieldStats, IgnoresNaNAndInf) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const std::vector<float> values = {1e-27f, nan, 3.0f, -inf, 1e-21f, 0.0f, inf, -2.0f};
    const FieldStats s = computeFieldStats(values);
    EXPECT_EQ(s.count, 8u);
    EXPECT_EQ(s.nanCount, 1u);
    EXPECT_EQ(s.infCount, 2u);
    EXPECT_DOUBLE_EQ(s.min, -2.0);
    EXPECT_DOUBLE_EQ(s.max, 3.0);
    EXPECT_NEAR(s.minPositive, 1e-27, 1e-33);
    std::uint64_t linear = 0, log = 0;
    for (auto c : s.linearHistogram) linear += c;
    for (auto c : s.logHistogram) log += c;
    EXPECT_EQ(linear, 5u);
    EXPECT_EQ(log + s.nonPositiveCount, 5u);
    EXPECT_EQ(s.nonPositiveCount, 2u);
    // Log bins span 1e-27 .. 3: the smallest value lands in the first bin, the largest in the last.
    EXPECT_EQ(s.logHistogram.front(), 1u);
    EXPECT_EQ(s.logHistogram.back(), 1u);
}

TEST(FieldStats, AllNaNAndConstant) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const FieldStats none = computeFieldStats(std::vector<float>{nan, nan});
    EXPECT_TRUE(std::isnan(none.min));
    EXPECT_EQ(none.finiteCount(), 0u);
    const FieldStats constant = computeFieldStats(std::vector<float>(10, 7.0f));
    EXPECT_EQ(constant.min, 7.0);
    EXPECT_EQ(constant.max, 7.0);
    EXPECT_EQ(constant.linearHistogram[0], 10u);
}

TEST(Volume, Issue20DefaultFieldIsTheFirstThatVaries) {
    Volume v;
    v.setPositions(std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    v.addField("nan", {NAN, NAN, NAN});
    v.addField("const", {3, 3, 3});
    v.addField("t", {1, 2, 3});
    v.addField("u", {4, 5, 6});
    v.finalize();
    EXPECT_TRUE(v.fields[0].stats.isConstant());
    EXPECT_TRUE(v.fields[1].stats.isConstant());
    EXPECT_FALSE(v.fields[2].stats.isConstant());
    EXPECT_EQ(defaultFieldIndex(v), 2u);
    v.fields.resize(2);
    EXPECT_EQ(defaultFieldIndex(v), 0u); // none varies: the first
    v.fields.clear();
    EXPECT_THROW(defaultFieldIndex(v), RangeError);
}

TEST(Spacing, DuplicatesAreCountedNotZero) {
    Volume v;
    auto p = grid(3, 0.5, glm::dvec3(0.0));
    p.push_back(p[4]);
    p.push_back(p[4]);
    v.setPositions(p);
    v.finalize();
    EXPECT_EQ(v.spacing().duplicates, 2u);
    EXPECT_NEAR(v.spacing().min, 0.5, 1e-7);
    EXPECT_NEAR(v.spacing().median, 0.5, 1e-7);
    ASSERT_FALSE(v.warnings.empty());
}

// Issue 20, defect 3: coincident points made the kd-tree search quadratic (80,000 identical points: 10 s) and
// the Spacing line vanished when all points coincide. The spacing is among the distinct positions, every
// point counted at its position's distance.
TEST(Spacing, Issue20ManyCoincidentPointsAndAFewDistinctOnes) {
    std::vector<glm::dvec3> p(80000, glm::dvec3(0.5));
    p.push_back({1.5, 0.5, 0.5});  // 1 from the cluster
    p.push_back({0.5, 2.5, 0.5});  // 2
    p.push_back({0.5, 0.5, 4.5});  // 4
    p.push_back({0.5, 0.5, 0.25}); // 0.25: the cluster's nearest neighbour
    Volume v;
    v.setPositions(p);
    v.finalize();
    const SpacingStats& s = v.spacing();
    EXPECT_EQ(s.duplicates, 79999u);
    EXPECT_EQ(s.sampled, p.size());
    EXPECT_NEAR(s.min, 0.25, 1e-6);
    EXPECT_NEAR(s.median, 0.25, 1e-6);
    EXPECT_NEAR(s.max, 4.0, 1e-6);
    EXPECT_NE(describeVolume(v).find("Spacing:  nearest neighbour min 0.25, median 0.25, max 4 (max/min 16), over "
                                     "80,004 points; 79,999 exact duplicates"),
              std::string::npos)
        << describeVolume(v);
    // A sample of them (above maxSamples) gives the same figures.
    std::vector<glm::vec3> f(v.positions.begin(), v.positions.end());
    const SpacingStats sampled = computeSpacing(f, 1000);
    EXPECT_EQ(sampled.sampled, 1000u);
    EXPECT_NEAR(sampled.median, 0.25, 1e-6);

    // Every point at one position: no distance, but the line says so.
    Volume same;
    same.setPositions(std::vector<glm::dvec3>(80000, glm::dvec3(1.0, 2.0, 3.0)));
    same.finalize();
    EXPECT_EQ(same.spacing().duplicates, 79999u);
    EXPECT_EQ(same.spacing().sampled, 0u);
    EXPECT_NE(describeVolume(same).find("Spacing:  none, all 80,000 points at one position (79,999 exact duplicates)"),
              std::string::npos)
        << describeVolume(same);
}

TEST(Spacing, VariesOverOrdersOfMagnitude) {
    // A fine cluster (spacing 1e-4) inside a coarse grid (spacing 1): the statistics show both.
    // Centred at 0, as Volume stores positions, so float resolution is not the limit.
    auto p = grid(10, 1.0, glm::dvec3(-4.5));
    const auto fine = grid(5, 1e-4, glm::dvec3(0.0));
    p.insert(p.end(), fine.begin(), fine.end());
    std::vector<glm::vec3> f(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) f[i] = glm::vec3(p[i]);
    const SpacingStats s = computeSpacing(f);
    EXPECT_NEAR(s.min, 1e-4, 1e-8);
    EXPECT_NEAR(s.max, 1.0, 1e-6);
    EXPECT_EQ(s.sampled, p.size());
}

TEST(Spacing, MatchesBruteForceOnRandomPoints) {
    std::mt19937 rng(7);
    std::vector<glm::vec3> p(2000);
    for (auto& q : p) q = glm::vec3(rng() / 4294967296.0, rng() / 4294967296.0, (rng() / 4294967296.0) * 1e-2);
    std::vector<float> brute(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        float best = std::numeric_limits<float>::infinity();
        for (std::size_t j = 0; j < p.size(); ++j) {
            const glm::vec3 d = p[i] - p[j];
            const float d2 = d.x * d.x + d.y * d.y + d.z * d.z;
            if (i != j && d2 > 0) best = std::min(best, d2);
        }
        brute[i] = std::sqrt(best);
    }
    std::sort(brute.begin(), brute.end());
    const SpacingStats s = computeSpacing(p);
    EXPECT_FLOAT_EQ(static_cast<float>(s.min), brute.front());
    EXPECT_FLOAT_EQ(static_cast<float>(s.max), brute.back());
    EXPECT_FLOAT_EQ(static_cast<float>(s.median), brute[brute.size() / 2]);
    // Above the sample limit the statistics come from a sample but stay close.
    const SpacingStats sampled = computeSpacing(p, 500);
    EXPECT_EQ(sampled.sampled, 500u);
    EXPECT_NEAR(sampled.median, s.median, 0.2 * s.median);
}

TEST(Cells, IndexBeyondPointsIsAnError) {
    Volume v;
    v.setPositions(grid(2, 1.0, glm::dvec3(0.0)));
    const std::uint32_t tet[] = {0, 1, 2, 8};
    v.cells.add(CellType::Tetra, tet);
    EXPECT_THROW(v.finalize(), Error);
}

TEST(Cells, CellDataBecomesPointsAtCellCentres) {
    const auto corners = grid(2, 2.0, glm::dvec3(0.0));
    Cells cells;
    const std::uint32_t hex[] = {0, 1, 3, 2, 4, 5, 7, 6};
    cells.add(CellType::Hexahedron, hex);
    const std::uint32_t tet[] = {0, 1, 2, 4};
    cells.add(CellType::Tetra, tet);
    std::vector<CellArray> arrays = {{"p", 1, {10.0, 20.0}}, {"v", 3, {1, 2, 2, 0, 0, 0}}};
    Volume v;
    convertCellDataToPoints(v, corners, cells, arrays);
    v.finalize();
    ASSERT_EQ(v.pointCount(), 2u);
    EXPECT_NEAR(v.absolutePosition(0).x, 1.0, 1e-6);
    EXPECT_NEAR(v.absolutePosition(1).y, 0.5, 1e-6);
    EXPECT_EQ(v.findField("p")->values[1], 20.0f);
    EXPECT_FLOAT_EQ(v.findField("v_Magnitude")->values[0], 3.0f);
    EXPECT_TRUE(v.cells.empty());
}

TEST(Summary, TextAndJsonNameTheFacts) {
    Volume v;
    v.sourcePath = "demo \"quoted\"";
    v.format = "test";
    v.setPositions(grid(3, 1.0, glm::dvec3(0.0)));
    std::vector<float> f(27, 1.0f);
    f[3] = std::numeric_limits<float>::quiet_NaN();
    v.addField("rho", f);
    const std::uint32_t tet[] = {0, 1, 3, 9};
    v.cells.add(CellType::Tetra, tet);
    v.finalize();
    const std::string text = describeVolume(v);
    EXPECT_NE(text.find("Points:   27"), std::string::npos) << text;
    EXPECT_NE(text.find("tetra 1"), std::string::npos) << text;
    EXPECT_NE(text.find("NaN 1"), std::string::npos) << text;
    const std::string json = volumeToJson(v);
    EXPECT_NE(json.find("\"points\": 27"), std::string::npos) << json;
    EXPECT_NE(json.find("\"nan\": 1"), std::string::npos) << json;
    EXPECT_NE(json.find("demo \\\"quoted\\\""), std::string::npos) << json;
    EXPECT_EQ(withThousands(1234567), "1,234,567");
    EXPECT_EQ(withThousands(12), "12");
    EXPECT_EQ(humanBytes(1536), "1.5 KiB");
}

TEST(Summary, Issue20SkippedCellsAreCountedByType) {
    Volume v;
    v.sourcePath = "skipped.vtu";
    v.setPositions(grid(2, 1.0, glm::dvec3(0.0)));
    v.addField("rho", std::vector<float>(8, 1.0f));
    v.skippedCells.add(CellTypeScheme::Vtk, 5, 10);
    v.skippedCells.add(CellTypeScheme::Vtk, 3, 2);
    v.finalize();
    ASSERT_EQ(v.warnings.size(), 1u);
    EXPECT_EQ(v.warnings[0], "skipped 12 cells that Slabcast does not keep: 2 lines (type 3), 10 triangles (type 5)");
    const std::string text = describeVolume(v);
    EXPECT_NE(text.find("skipped 12 cells that Slabcast does not keep: 2 lines (type 3), 10 triangles (type 5)"),
              std::string::npos)
        << text;
    const std::string json = volumeToJson(v);
    EXPECT_NE(json.find("\"skipped\": 12"), std::string::npos) << json;
    EXPECT_NE(json.find("\"skipped_by_type\": [{\"scheme\": \"vtk\", \"type\": 3, \"name\": \"line\", \"count\": 2}, "
                        "{\"scheme\": \"vtk\", \"type\": 5, \"name\": \"triangle\", \"count\": 10}]"),
              std::string::npos)
        << json;
    SkippedCells other;
    other.add(CellTypeScheme::Gmsh, 15);
    other.add(CellTypeScheme::Vtk, 99);
    other.add(CellTypeScheme::Vtk, 1, 0); // nothing
    EXPECT_EQ(other.describe(), "1 cell type (type 99), 1 point (Gmsh type 15)");
    other.add(v.skippedCells);
    EXPECT_EQ(other.total(), 14u);
}

TEST(Volume, Issue17PolyhedronFacesAreStoredCheckedAndCounted) {
    Volume v;
    v.setPositions(grid(2, 1.0, glm::dvec3(0.0))); // the unit cube's corners, x fastest
    v.addField("rho", std::vector<float>(8, 1.0f));
    const std::uint32_t tet[] = {0, 1, 2, 4};
    v.cells.add(CellType::Tetra, tet);
    const std::size_t before = v.memoryBytes();
    EXPECT_TRUE(v.cells.faceOffsets.empty()); // no polyhedron, no face offsets
    const std::uint32_t points[] = {0, 1, 2, 3, 4, 5, 6, 7};
    const std::vector<std::uint32_t> faces{4, 0, 2, 3, 1, 4, 4, 5, 7, 6, 4, 0, 1, 5, 4,
                                           4, 2, 6, 7, 3, 4, 0, 4, 6, 2, 4, 1, 3, 7, 5};
    v.cells.addPolyhedron(points, faces);
    v.cells.add(CellType::Tetra, tet);
    EXPECT_EQ(v.cells.faceOffsets, (std::vector<std::uint64_t>{0, 0, 30, 30}));
    EXPECT_TRUE(v.cells.faces(0).empty());
    EXPECT_EQ(v.cells.faces(1).size(), 30u);
    EXPECT_GE(v.memoryBytes(), before + 30 * sizeof(std::uint32_t) + 4 * sizeof(std::uint64_t));
    int count = 0;
    forEachFace(v.cells.faces(1), [&](std::span<const std::uint32_t> f) { count += f.size() == 4; });
    EXPECT_EQ(count, 6);
    v.finalize();

    // Appending shifts the corners of faces, not their counts.
    Cells both = v.cells;
    both.append(v.cells, 8);
    EXPECT_EQ(both.size(), 6u);
    EXPECT_EQ(both.faces(4)[0], 4u);
    EXPECT_EQ(both.faces(4)[1], 8u);
    EXPECT_EQ(both.corners(5)[3], 12u);

    EXPECT_EQ(checkFaceStream(faces, 8), std::nullopt);
    EXPECT_EQ(checkFaceStream(faces, 7), "face 1 at value 5 refers to point 7, but there are only 7 points");
    EXPECT_EQ(checkFaceStream(std::vector<std::uint32_t>{3, 0, 1, 2, 2, 0, 1}, 8),
              "face 1 at value 4 has 2 corners, expected at least 3");
    EXPECT_EQ(checkFaceStream(std::vector<std::uint32_t>{3, 0, 1, 2, 5, 0, 1}, 8),
              "face 1 at value 4 claims 5 corners, but 2 values remain");
    EXPECT_EQ(checkFaceStream(std::vector<std::uint32_t>{3, 0, 1, 2, 3, 0, 1, 3}, 8),
              "2 faces, expected at least 4 for a polyhedron");
    // finalize() refuses a malformed stream that a reader let through.
    Volume bad = v;
    bad.cells.faceStream[5] = 40;
    EXPECT_THROW(bad.finalize(), Error);
}
