// SPDX-License-Identifier: BSD-3-Clause
// End to end on the real data sets: readVolume (content sniffing included) reproduces the counts that VTK 9.1
// reads, as listed in ../shared/data/README.md. Skips when the data folder is absent.
#include "io/volume_reader.h"
#include "test_support.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

using namespace slabcast;

namespace {

std::size_t cellsOfType(const Volume& v, CellType t) {
    return static_cast<std::size_t>(std::count(v.cells.types.begin(), v.cells.types.end(), t));
}

const Field& field(const Volume& v, std::string_view name) {
    const Field* f = v.findField(name);
    if (!f) {
        std::string names;
        for (const Field& g : v.fields) names += " " + g.name;
        throw std::runtime_error("no field " + std::string(name) + "; fields:" + names);
    }
    return *f;
}

} // namespace

TEST(RealData, BluntfinPlot3dAndTetsAgree) {
    SLABCAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    SLABCAST_REQUIRE_DATA(vtu, "bluntfin/bluntfin_tets.vtu");
    const Volume grid = readVolume(xyz); // finds bluntfinq.bin beside it
    EXPECT_EQ(grid.pointCount(), 40960u);
    EXPECT_EQ(cellsOfType(grid, CellType::Hexahedron), 37479u);
    const Field& rho = field(grid, "Density");
    EXPECT_NEAR(rho.stats.min, 0.19, 0.01);
    EXPECT_NEAR(rho.stats.max, 4.98, 0.01);
    EXPECT_NEAR(field(grid, "StagnationEnergy").stats.min, 0.77, 0.01);
    EXPECT_NEAR(field(grid, "StagnationEnergy").stats.max, 25.2, 0.1);

    const Volume tets = readVolume(vtu);
    EXPECT_EQ(tets.pointCount(), 40960u);
    EXPECT_EQ(cellsOfType(tets, CellType::Tetra), 187395u);
    const Field& rho2 = field(tets, "Density");
    ASSERT_EQ(rho2.values.size(), rho.values.size());
    for (std::size_t i = 0; i < rho.values.size(); ++i) ASSERT_FLOAT_EQ(rho.values[i], rho2.values[i]) << "point " << i;
    for (std::size_t i = 0; i < grid.pointCount(); i += 97)
        ASSERT_NEAR(glm::distance(grid.absolutePosition(i), tets.absolutePosition(i)), 0.0, 1e-5) << "point " << i;
}

TEST(RealData, FireUg) {
    SLABCAST_REQUIRE_DATA(path, "fire_ug/fire_ug.vtu");
    const Volume v = readVolume(path);
    EXPECT_EQ(v.pointCount(), 12323u);
    EXPECT_EQ(cellsOfType(v, CellType::Hexahedron), 10462u);
    const Field& t = field(v, "t");
    EXPECT_NEAR(t.stats.min, 298.0, 0.5);
    EXPECT_NEAR(t.stats.max, 692.0, 0.5);
}

TEST(RealData, PostLegacyBinary) {
    SLABCAST_REQUIRE_DATA(path, "post/post.vtk");
    const Volume v = readVolume(path);
    EXPECT_EQ(v.pointCount(), 2288u);
    EXPECT_EQ(cellsOfType(v, CellType::Tetra), 8750u);
    const Field& p = field(v, "Pressure");
    EXPECT_NEAR(p.stats.min, 0.355, 0.001);
    EXPECT_NEAR(p.stats.max, 1.64, 0.01);
}

TEST(RealData, EnzoLeafCellsMatchThePointList) {
    SLABCAST_REQUIRE_DATA(hierarchy, "enzo_amr/DD0010/moving7_0010.hierarchy");
    SLABCAST_REQUIRE_DATA(csv, "enzo_amr/enzo_points.csv");
    const Volume amr = readVolume(hierarchy);
    const Volume points = readVolume(csv);
    ASSERT_EQ(amr.pointCount(), 27077u);
    ASSERT_EQ(points.pointCount(), 27077u);
    // Match the two clouds by position, then compare density point by point.
    // The finest cells are 1/2048 wide, so centres rounded to 1/8192 are distinct and robust to the CSV's
    // seven significant digits.
    auto key = [](const glm::dvec3& p) {
        return std::array<long long, 3>{std::llround(p.x * 8192), std::llround(p.y * 8192), std::llround(p.z * 8192)};
    };
    std::map<std::array<long long, 3>, std::size_t> byPosition;
    for (std::size_t i = 0; i < points.pointCount(); ++i) byPosition[key(points.absolutePosition(i))] = i;
    const Field& d1 = field(amr, "Density");
    const Field& d2 = field(points, "density");
    std::size_t matched = 0;
    for (std::size_t i = 0; i < amr.pointCount(); ++i) {
        auto it = byPosition.find(key(amr.absolutePosition(i)));
        if (it == byPosition.end()) continue;
        ++matched;
        EXPECT_NEAR(d1.values[i], d2.values[it->second], 1e-6 * std::abs(d2.values[it->second])) << "point " << i;
    }
    EXPECT_EQ(matched, 27077u);
    EXPECT_LT(d1.stats.min, 1e-27);
    EXPECT_GT(d1.stats.max, 1e-21);
}
