// SPDX-License-Identifier: BSD-3-Clause
#include "cli/accuracy_command.h"
#include "cli/cli.h"
#include "data/volume.h"
#include "io/exr_writer.h"
#include "io/vtk_xml_writer.h"
#include "run_cli.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

using namespace slabcast;

namespace {

using Result = test::CliResult;
using test::runCli;

std::vector<std::vector<std::string>> readCsv(const std::filesystem::path& path) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(test::readFileBytes(path));
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> row;
        std::stringstream fields(line);
        std::string item;
        while (std::getline(fields, item, ','))
            row.push_back(item);
        rows.push_back(row);
    }
    return rows;
}

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size()))
        ++n;
    return n;
}

// A unit cube of 6 x 6 x 6 grid points split into 125 voxels, every value `value`.
Volume constantCube(float value) {
    constexpr int kSide = 6;
    Volume v;
    v.sourcePath = "constant cube";
    v.setPositions(std::size_t(kSide * kSide * kSide), [](std::size_t i) {
        const int x = int(i % kSide), y = int(i / kSide % kSide), z = int(i / (kSide * kSide));
        return glm::dvec3(x, y, z) / double(kSide - 1);
    });
    auto id = [](int x, int y, int z) { return std::uint32_t(x + kSide * (y + kSide * z)); };
    for (int z = 0; z + 1 < kSide; ++z)
        for (int y = 0; y + 1 < kSide; ++y)
            for (int x = 0; x + 1 < kSide; ++x) {
                const std::uint32_t c[8] = {id(x, y, z),     id(x + 1, y, z),     id(x, y + 1, z),
                                            id(x + 1, y + 1, z), id(x, y, z + 1), id(x + 1, y, z + 1),
                                            id(x, y + 1, z + 1), id(x + 1, y + 1, z + 1)};
                v.cells.add(CellType::Voxel, c);
            }
    v.addField("c", std::vector<float>(v.pointCount(), value));
    v.finalize();
    return v;
}

} // namespace

TEST(CliBenchAccuracy, SmallGridWritesCsvAndSvg) {
    const auto dir = test::scratchDir();
    const std::string prefix = (dir / "halos").string();
    const Result r = runCli({"bench-accuracy", "demo:halos", "--points", "3000", "--views", "1", "--size", "48x48",
                             "--slabs", "25,50", "--classifications", "fragment", "--occupancy", "on,off",
                             "--min-points", "1000", "-o", prefix});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("Pareto front"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("RMSE uncorrected"), std::string::npos) << r.out;
    const auto rows = readCsv(prefix + ".csv");
    ASSERT_GE(rows.size(), 2u);
    std::stringstream header;
    for (std::size_t i = 0; i < rows[0].size(); ++i)
        header << (i ? "," : "") << rows[0][i];
    EXPECT_EQ(header.str(), cli::kAccuracyCsvHeader);
    std::map<std::string, std::size_t> column;
    for (std::size_t i = 0; i < rows[0].size(); ++i)
        column[rows[0][i]] = i;
    for (const char* name : {"data", "view", "level", "points", "boundary", "classification", "thickness_correction", "occupancy",
                             "transform_ms", "slice_ms", "mesh_ms", "cull_ms", "compositing_ms", "frame_ms", "rmse",
                             "max_error", "psnr_db", "ssim"})
        EXPECT_TRUE(column.count(name)) << name;
    std::set<std::string> levels, boundaries, corrections, occupancies;
    for (std::size_t i = 1; i < rows.size(); ++i) {
        ASSERT_EQ(rows[i].size(), rows[0].size()) << "row " << i;
        levels.insert(rows[i][column["level"]]);
        boundaries.insert(rows[i][column["boundary"]]);
        corrections.insert(rows[i][column["thickness_correction"]]);
        occupancies.insert(rows[i][column["occupancy"]]);
        const double rmse = std::stod(rows[i][column["rmse"]]);
        EXPECT_TRUE(std::isfinite(rmse) && rmse >= 0.0 && rmse < 1.0) << rmse;
        EXPECT_GT(std::stod(rows[i][column["frame_ms"]]), 0.0);
    }
    EXPECT_GE(levels.size(), 2u) << "3000 points with --min-points 1000 give at least two levels";
    EXPECT_EQ(boundaries, (std::set<std::string>{"hull", "nearest", "transparent"}));
    EXPECT_EQ(corrections, (std::set<std::string>{"on", "off"}));
    EXPECT_EQ(occupancies, (std::set<std::string>{"on", "off"}));
    // Per level: (2 target slab counts + the fixed points per slab) x 3 boundaries x 2 occupancies x 1
    // classification x 2 corrections.
    EXPECT_EQ(rows.size() - 1, levels.size() * 3 * 3 * 2 * 2);
    const std::string svg = test::readFileBytes(prefix + ".svg");
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_EQ(count(svg, "class=\"marker\""), rows.size() - 1);
    EXPECT_EQ(count(svg, "class=\"front\""), 1u);
}

TEST(CliBenchAccuracy, BadOptionsExitTwo) {
    const auto dir = test::scratchDir();
    const std::string prefix = (dir / "x").string();
    const std::vector<std::vector<std::string>> bad = {
        {"bench-accuracy"},
        {"bench-accuracy", "demo:halos", "--views", "0", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--views", "8", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--levels", "some", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--size", "0x5", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--boundaries", "hull,convex", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--slabs", "25,x", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--bogus", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--tilt", "90", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--classifications", "", "-o", prefix},
        {"bench-accuracy", "demo:halos", "--occupancy", "maybe", "-o", prefix},
        {"bench-accuracy", "demo:nothing", "-o", prefix},
        {"bench-accuracy", "demo:halos", "-o", (dir / "no" / "such" / "folder").string()},
        {"reference", "demo:halos"},
        {"reference", "demo:halos", "-o", (dir / "x.tiff").string()},
        {"reference", "demo:halos", "--size", "3", "-o", (dir / "x.exr").string()},
    };
    for (const auto& args : bad) {
        const Result r = runCli(args);
        EXPECT_EQ(r.code, cli::kExitBadInput) << args.back() << ": " << r.out << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(prefix + ".csv"));
    EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
}

TEST(CliReference, DemoExrHasFiniteNonZeroAlpha) {
    const auto dir = test::scratchDir();
    const std::string exr = (dir / "halos.exr").string();
    const Result r = runCli({"reference", "demo:halos", "--points", "2000", "--size", "40x32", "--float", "-o", exr});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("tets"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("intervals"), std::string::npos) << r.out;
    const ExrInfo info = readExrInfo(exr);
    EXPECT_EQ(info.width, 40);
    EXPECT_EQ(info.height, 32);
    std::map<std::string, std::string> attributes(info.attributes.begin(), info.attributes.end());
    EXPECT_EQ(attributes["slabcast.renderer"], "reference");
    EXPECT_NE(attributes["slabcast.camera"].find("projection perspective"), std::string::npos);
    const ImageRgba image = readExr(exr);
    double alpha = 0.0;
    for (const glm::vec4& p : image.pixels()) {
        for (int c = 0; c < 4; ++c)
            ASSERT_TRUE(std::isfinite(p[c]));
        EXPECT_GE(p.w, 0.0f);
        EXPECT_LE(p.w, 1.0f);
        alpha += p.w;
    }
    EXPECT_GT(alpha, 10.0) << "the reference shows the data";
}

TEST(CliReference, AgreesWithRenderOnAConstantCube) {
    const auto dir = test::scratchDir();
    const auto cube = dir / "cube.vtu";
    writeVtkXml(constantCube(0.5f), cube);
    // White, opacity 0.5 per unit distance everywhere: alpha = 1 - exp(-0.5) through the unit depth.
    const auto preset = test::writeFile(dir / "p.json", R"([{"Name": "flat", "RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1],
        "Points": [0, 0.5, 0.5, 0, 1, 0.5, 0.5, 0]}])");
    const std::vector<std::string> common = {"--tf", preset.string(), "--unit-distance", "1", "--view", "+z",
                                             "--ortho", "--parallel-scale", "1", "--size", "32x32", "--float"};
    std::vector<std::string> ref = {"reference", cube.string(), "-o", (dir / "ref.exr").string()};
    // One slab: the grid's six point planes are at the slab boundaries' z values, and with more slabs the
    // slicer isolates each plane in a slab 2^-20 thick, leaving the gaps between the planes undrawn (a known
    // degenerate case of the previewer, reported by bench-accuracy; not what this test is about).
    std::vector<std::string> ren = {"render", cube.string(), "--compositor", "cpu", "--boundary", "hull",
                                    "--slabs", "1", "-o", (dir / "ren.exr").string()};
    ref.insert(ref.end(), common.begin(), common.end());
    ren.insert(ren.end(), common.begin(), common.end());
    const Result a = runCli(ref);
    ASSERT_EQ(a.code, 0) << a.err;
    EXPECT_NE(a.out.find("from 125 cells"), std::string::npos) << a.out;
    const Result b = runCli(ren);
    ASSERT_EQ(b.code, 0) << b.err;
    const ImageRgba x = readExr(dir / "ref.exr");
    const ImageRgba y = readExr(dir / "ren.exr");
    ASSERT_EQ(x.width(), y.width());
    const double expected = 1.0 - std::exp(-0.5);
    // The centre pixel lies well inside the cube's footprint (half the frame wide).
    EXPECT_NEAR(x.at(16, 16).w, expected, 1e-5);
    EXPECT_NEAR(y.at(16, 16).w, expected, 1e-4);
    int inside = 0, differ = 0;
    for (int row = 0; row < x.height(); ++row)
        for (int col = 0; col < x.width(); ++col) {
            const float ax = x.at(col, row).w, ay = y.at(col, row).w;
            if (ax > 0.0f) ++inside;
            if (std::abs(ax - ay) > 1e-3f) ++differ;
        }
    EXPECT_GT(inside, 100) << "the cube covers the middle of the frame";
    EXPECT_LE(differ, 2 * 32) << "at most the pixels of the footprint's edge differ";
}
