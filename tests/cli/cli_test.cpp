// SPDX-License-Identifier: BSD-3-Clause
#include "cli/cli.h"
#include "io/exr_writer.h"
#include "model/session.h"
#include "run_cli.h"
#include "test_support.h"

#include <QImage>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>

#include <sstream>

using namespace slabcast;

namespace {

using Result = test::CliResult;
using test::runCli;

} // namespace

TEST(Cli, UsageAndUnknownCommand) {
    EXPECT_EQ(runCli({}).code, cli::kExitBadInput);
    const Result help = runCli({"help"});
    EXPECT_EQ(help.code, 0);
    EXPECT_NE(help.out.find("info FILE"), std::string::npos);
    const Result bad = runCli({"frobnicate"});
    EXPECT_EQ(bad.code, cli::kExitBadInput);
    EXPECT_NE(bad.err.find("unknown command 'frobnicate'"), std::string::npos);
    EXPECT_EQ(runCli({"info", "a", "--bogus"}).code, cli::kExitBadInput);
}

TEST(Cli, InfoOnBadInputExitsTwoWithTheMessage) {
    const auto dir = test::scratchDir();
    const auto empty = test::writeFile(dir / "empty.vtu", "");
    const Result r = runCli({"info", empty.string()});
    EXPECT_EQ(r.code, cli::kExitBadInput);
    EXPECT_NE(r.err.find("empty.vtu: the file is empty"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
}

TEST(Cli, GenerateThenInfoRoundTrip) {
    const auto dir = test::scratchDir();
    const std::string out = (dir / "ml.vtu").string();
    const Result g = runCli({"generate", "--scene", "marschner-lobb", "--points", "5000", "--tets", "-o", out});
    ASSERT_EQ(g.code, 0) << g.err;
    const Result info = runCli({"info", out, "--json"});
    ASSERT_EQ(info.code, 0) << info.err;
    EXPECT_NE(info.out.find("\"points\": 5000"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("\"tetra\": "), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("marschner_lobb"), std::string::npos) << info.out;
    const Result nope = runCli({"generate", "--scene", "nope", "-o", out});
    EXPECT_EQ(nope.code, cli::kExitBadInput);
    EXPECT_NE(nope.err.find("expected halos, marschner-lobb or boundary-layer"), std::string::npos) << nope.err;
    EXPECT_EQ(runCli({"generate", "--points", "3", "-o", out}).code, cli::kExitBadInput);
    EXPECT_EQ(runCli({"generate", "--points", "many", "-o", out}).code, cli::kExitBadInput);
}

TEST(Cli, BoundaryLayerSceneKeepsItsHexahedra) {
    const auto dir = test::scratchDir();
    const std::string out = (dir / "bl.vtu").string();
    const Result g = runCli({"generate", "--scene", "boundary-layer", "--points", "5000", "-o", out});
    ASSERT_EQ(g.code, 0) << g.err;
    const Result info = runCli({"info", out, "--json"});
    ASSERT_EQ(info.code, 0) << info.err;
    // 5000 requested: nr = round(cbrt(5000 / 1.5)) = 15, a 15 x 45 x 8 grid, 14 x 45 x 7 hexahedra.
    EXPECT_NE(info.out.find("\"points\": 5400"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("\"hexahedron\": 4410"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("temperature"), std::string::npos) << info.out;
    // As a demo: the occupancy takes the cells' boundary, so rays through the post draw nothing.
    const Result r = runCli({"render", "demo:boundary-layer", "--points", "5000", "--size", "64x64", "--compositor",
                             "cpu", "-o", (dir / "bl.png").string()});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("Occupancy: the boundary of the cells"), std::string::npos) << r.out;
}

TEST(Cli, DemoSessionRecordsThePointCount) {
    const auto dir = test::scratchDir();
    const std::string session = (dir / "demo.slabcast").string();
    const std::string first = (dir / "first.png").string(), again = (dir / "again.png").string();
    const Result r = runCli({"render", "demo:halos", "--points", "3000", "--size", "48x48", "--compositor", "cpu",
                             "-o", first, "--save-session", session});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(test::readFileBytes(session).find("\"demo:halos?points=3000&seed=1\""), std::string::npos);
    const Result replay = runCli({"render", session, "--compositor", "cpu", "-o", again});
    ASSERT_EQ(replay.code, 0) << replay.err;
    EXPECT_NE(replay.out.find("3,000 points"), std::string::npos) << replay.out;
    EXPECT_EQ(test::readFileBytes(first), test::readFileBytes(again));
    const Result bad = runCli({"render", "demo:halos?points=many", "-o", again});
    EXPECT_EQ(bad.code, cli::kExitBadInput);
    EXPECT_NE(bad.err.find("points=many"), std::string::npos) << bad.err;
}

TEST(Cli, ReferenceOfAClippedSessionClipsToo) {
    const auto dir = test::scratchDir();
    const std::string session = (dir / "clipped.slabcast").string();
    const Result r = runCli({"render", "demo:halos", "--points", "3000", "--size", "48x48", "--compositor", "cpu",
                             "--clip", "0.1,0.1,0.1,0.6,0.6,0.6", "-o", (dir / "p.png").string(), "--save-session",
                             session});
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string full = (dir / "full.png").string(), clipped = (dir / "clipped.png").string();
    const Result ref = runCli({"reference", session, "-o", clipped});
    ASSERT_EQ(ref.code, 0) << ref.err;
    EXPECT_NE(ref.out.find("Clip box: the data inside it"), std::string::npos) << ref.out;
    ASSERT_EQ(runCli({"reference", session, "--clip", "-1,-1,-1,2,2,2", "-o", full}).code, 0);
    EXPECT_NE(test::readFileBytes(full), test::readFileBytes(clipped));
    const Result bad = runCli({"reference", session, "--clip", "1,1,1,0,0,0", "-o", full});
    EXPECT_EQ(bad.code, cli::kExitBadInput);
    EXPECT_NE(bad.err.find("inverted"), std::string::npos) << bad.err;
}

TEST(Cli, InfoOnRealFiles) {
    SLABCAST_REQUIRE_DATA(post, "post/post.vtk");
    const Result r = runCli({"info", post.string()});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("Points:   2,288"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("tetra 8,750"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Pressure"), std::string::npos) << r.out;
}

namespace {

double meanAbsDifference(const ImageRgba& a, const ImageRgba& b) {
    if (a.width() != b.width() || a.height() != b.height()) return 1e30;
    double sum = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c)
            sum += std::abs(a.pixels()[i][c] - b.pixels()[i][c]);
    return sum / (4.0 * double(a.pixelCount()));
}

} // namespace

TEST(CliRender, CpuExrWithAttributesAndPng) {
    const auto dir = test::scratchDir();
    const std::string exr = (dir / "halos.exr").string();
    const Result r = runCli({"render", "demo:halos", "--points", "5000", "--compositor", "cpu", "--size", "96x64",
                             "--field", "temperature", "--view", "-z", "--float", "-o", exr});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("with cpu"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("transform "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Wrote "), std::string::npos) << r.out;
    const ExrInfo info = readExrInfo(exr);
    EXPECT_EQ(info.width, 96);
    EXPECT_EQ(info.height, 64);
    EXPECT_EQ(info.pixelType, ExrPixelType::Float);
    std::map<std::string, std::string> attributes(info.attributes.begin(), info.attributes.end());
    EXPECT_EQ(attributes["slabcast.field"], "temperature");
    EXPECT_EQ(attributes["slabcast.compositor"], "cpu");
    EXPECT_NE(attributes["slabcast.camera"].find("projection perspective"), std::string::npos);
    EXPECT_EQ(attributes["slabcast.transferFunctionHash"].size(), 16u);
    EXPECT_EQ(attributes["slabcast.clipBox"], "none");
    EXPECT_NE(attributes["slabcast.colorMapRange"].find(','), std::string::npos) << attributes["slabcast.colorMapRange"];
    const ImageRgba image = readExr(exr);
    double alpha = 0.0;
    for (const glm::vec4& p : image.pixels())
        alpha += p.w;
    EXPECT_GT(alpha, 100.0) << "the frame shows the data";

    const std::string png = (dir / "halos.png").string();
    const Result q = runCli({"render", "demo:halos", "--points", "5000", "--compositor", "cpu", "--size", "40x30",
                             "--ortho", "-o", png});
    ASSERT_EQ(q.code, 0) << q.err;
    EXPECT_EQ(test::readFileBytes(png).substr(1, 3), "PNG");
}

// Issue 17: the PNG holds the transfer function's colours and the background as ParaView shows them — the
// values as they are, 8-bit, no sRGB encode (which made the 0.1 background 89/255 where ParaView shows 26) —
// and the EXR says what it holds.
// Issue 19, item 4: the EXR records the clip box and the colour map's range and scale.
TEST(CliRender, Issue19ExrRecordsTheClipBoxAndTheColourMap) {
    const auto dir = test::scratchDir();
    const std::string exr = (dir / "clipped.exr").string();
    const Result r = runCli({"render", "demo:halos", "--points", "3000", "--compositor", "cpu", "--size", "32x32",
                             "--field", "density", "--log", "--clip", "-0.25,-0.5,0,0.5,0.125,1", "-o", exr});
    ASSERT_EQ(r.code, 0) << r.err;
    std::map<std::string, std::string> a;
    for (const auto& [key, value] : readExrInfo(exr).attributes) a[key] = value;
    EXPECT_EQ(a["slabcast.clipBox"], "min -0.25,-0.5,0 max 0.5,0.125,1");
    EXPECT_EQ(a["slabcast.colorMapScale"], "log");
    const std::string range = a["slabcast.colorMapRange"];
    ASSERT_NE(range.find(','), std::string::npos) << range;
    EXPECT_GT(std::stod(range.substr(0, range.find(','))), 0.0) << "a log range starts above 0: " << range;
    EXPECT_LT(std::stod(range.substr(0, range.find(','))), std::stod(range.substr(range.find(',') + 1))) << range;
}

TEST(CliRender, PngShowsColoursAndBackgroundAsParaViewDoes) {
    const auto dir = test::scratchDir();
    const std::string exr = (dir / "frame.exr").string(), png = (dir / "frame.png").string();
    const std::vector<std::string> common = {"render", "demo:halos", "--points", "5000", "--compositor", "cpu",
                                             "--size", "48x40", "--background", "0.1,0.5,0.9"};
    auto withOutput = [&](const std::vector<std::string>& extra) {
        std::vector<std::string> a = common;
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    };
    const Result e = runCli(withOutput({"--float", "-o", exr}));
    ASSERT_EQ(e.code, 0) << e.err;
    const Result q = runCli(withOutput({"-o", png}));
    ASSERT_EQ(q.code, 0) << q.err;
    const ExrInfo info = readExrInfo(exr);
    const std::map<std::string, std::string> attributes(info.attributes.begin(), info.attributes.end());
    ASSERT_TRUE(attributes.count("slabcast.colorEncoding"));
    EXPECT_NE(attributes.at("slabcast.colorEncoding").find("not linearized"), std::string::npos);

    const ImageRgba flat = readExr(exr).flattenOver({0.1, 0.5, 0.9});
    QImage image(QString::fromStdString(png));
    ASSERT_FALSE(image.isNull());
    image = image.convertToFormat(QImage::Format_RGB888);
    ASSERT_EQ(image.width(), flat.width());
    int background = 0, lit = 0;
    for (int row = 0; row < flat.height(); ++row)
        for (int col = 0; col < flat.width(); ++col) {
            const QRgb got = image.pixel(col, row);
            const glm::vec4 p = flat.at(col, row);
            const int want[3] = {int(std::lround(255.0f * std::clamp(p.x, 0.0f, 1.0f))),
                                 int(std::lround(255.0f * std::clamp(p.y, 0.0f, 1.0f))),
                                 int(std::lround(255.0f * std::clamp(p.z, 0.0f, 1.0f)))};
            // Two renders: within a unit of rounding (an sRGB encode would be tens of units off).
            ASSERT_LE(std::abs(qRed(got) - want[0]), 1) << col << ", " << row;
            ASSERT_LE(std::abs(qGreen(got) - want[1]), 1) << col << ", " << row;
            ASSERT_LE(std::abs(qBlue(got) - want[2]), 1) << col << ", " << row;
            if (got == qRgb(26, 128, 230)) ++background; // 0.1, 0.5, 0.9 as ParaView draws them
            else ++lit;
        }
    EXPECT_GT(background, 0) << "the corners show the background";
    EXPECT_GT(lit, 0) << "the frame shows the data";
}

TEST(CliRender, PresetFromParaViewIsUsed) {
    const auto dir = test::scratchDir();
    const auto preset = test::writeFile(dir / "p.json", R"([{"Name": "band", "RGBPoints": [0, 1, 0, 0, 1, 1, 0, 0],
        "Points": [0, 0, 0.5, 0, 1, 0, 0.5, 0]}])");
    const std::string exr = (dir / "empty.exr").string();
    const Result r = runCli({"render", "demo:halos", "--points", "3000", "--compositor", "cpu", "--size", "32x32",
                             "--tf", preset.string(), "-o", exr});
    ASSERT_EQ(r.code, 0) << r.err;
    const ImageRgba image = readExr(exr);
    double alpha = 0.0;
    for (const glm::vec4& p : image.pixels())
        alpha += p.w;
    EXPECT_EQ(alpha, 0.0) << "a preset of zero opacity draws nothing";
    EXPECT_NE(r.out.find("culled"), std::string::npos);
}

TEST(CliRender, BadOptionsExitTwoAndWriteNothing) {
    const auto dir = test::scratchDir();
    const std::string exr = (dir / "x.exr").string();
    const std::vector<std::vector<std::string>> bad = {
        {"render", "demo:halos", "--view", "sideways", "-o", exr},
        {"render", "demo:halos", "--size", "0x10", "-o", exr},
        {"render", "demo:halos", "--size", "big", "-o", exr},
        {"render", "demo:halos", "-o", (dir / "x.tiff").string()},
        {"render", "demo:halos", "--level", "2", "-o", exr},
        {"render", "demo:halos", "--points", "1000", "--field", "nope", "-o", exr},
        {"render", "demo:halos", "--tf", (dir / "missing.json").string(), "-o", exr},
        {"render", "demo:halos", "--compositor", "vulkan", "-o", exr},
        {"render", "demo:halos", "--camera", "1,2,3", "-o", exr},
        {"render", "demo:halos", "--slabs", "0", "-o", exr},
        {"render", (dir / "missing.vtu").string(), "-o", exr},
        {"render", "demo:halos"},
        {"render", "demo:halos", "--occupancy", "maybe", "-o", exr},
        {"render", "demo:halos", "--surface", "round", "-o", exr},
        {"render", "demo:halos", "--surface", "concave=wide", "-o", exr},
        {"render", "demo:halos", "--surface", "concave=-1", "-o", exr},
        {"render", "demo:halos", "--surface", "concaveish", "-o", exr},
    };
    for (const auto& args : bad) {
        const Result r = runCli(args);
        EXPECT_EQ(r.code, cli::kExitBadInput) << args[2] << ": " << r.err;
        EXPECT_FALSE(r.err.empty());
    }
    EXPECT_NE(runCli(bad[5]).err.find("fields: density, temperature"), std::string::npos);
    EXPECT_NE(runCli(bad[6]).err.find("missing.json"), std::string::npos);
    EXPECT_NE(runCli(bad[13]).err.find("unknown surface 'round': expected auto, convex, concave or concave=ALPHA"),
              std::string::npos);
    EXPECT_NE(runCli(bad[14]).err.find("expects a number, got 'wide'"), std::string::npos);
    EXPECT_NE(runCli(bad[15]).err.find("alpha outside (0, inf)"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(exr));
}

// Issue 17: --surface picks the occupancy's surface (render and build), and "Occupancy:" names it.
TEST(CliRender, Issue17SurfaceOptionChoosesTheConvexOrConcaveHull) {
    const auto dir = test::scratchDir();
    const auto render = [&](const std::string& input, std::vector<std::string> options, const std::string& out) {
        std::vector<std::string> args = {"render", input, "--points", "3000", "--compositor", "cpu", "--size",
                                         "48x48", "--float", "-o", (dir / out).string()};
        args.insert(args.end(), options.begin(), options.end());
        return runCli(args);
    };
    const Result convex = render("demo:halos", {"--surface", "convex"}, "convex.exr");
    ASSERT_EQ(convex.code, 0) << convex.err;
    EXPECT_NE(convex.out.find("Occupancy: the convex hull of the points, "), std::string::npos) << convex.out;
    const Result concave = render("demo:halos", {"--surface", "concave"}, "concave.exr");
    ASSERT_EQ(concave.code, 0) << concave.err;
    EXPECT_NE(concave.out.find("Occupancy: the concave hull of the points (alpha "), std::string::npos) << concave.out;
    std::map<std::string, std::string> attributes;
    for (const auto& [k, v] : readExrInfo((dir / "concave.exr").string()).attributes) attributes[k] = v;
    EXPECT_NE(attributes["slabcast.occupancy"].find("the concave hull of the points (alpha "), std::string::npos);
    const Result set = render("demo:halos", {"--surface", "concave=0.5"}, "set.exr");
    ASSERT_EQ(set.code, 0) << set.err;
    EXPECT_NE(set.out.find("Occupancy: the concave hull of the points (alpha 0.5), "), std::string::npos) << set.out;
    // An alpha below every tetrahedron's: a warning, and the occupancy is off.
    const Result tiny = render("demo:halos", {"--surface", "concave=1e-20"}, "tiny.exr");
    ASSERT_EQ(tiny.code, 0) << tiny.err;
    EXPECT_NE(tiny.out.find("warning: the concave hull with alpha 1e-20 has no tetrahedron inside"), std::string::npos)
        << tiny.out;
    EXPECT_NE(tiny.out.find("Occupancy: off"), std::string::npos) << tiny.out;

    // build stores the chosen surface; render of the hierarchy uses it, or recomputes what --surface asks.
    const std::string data = (dir / "cloud.vtu").string(), slabh = (dir / "cloud.slabh").string();
    ASSERT_EQ(runCli({"generate", "--scene", "halos", "--points", "3000", "-o", data}).code, 0);
    const Result built = runCli({"build", data, "--surface", "concave", "--min-points", "500", "-o", slabh});
    ASSERT_EQ(built.code, 0) << built.err;
    EXPECT_NE(built.out.find("Boundary surface: the concave hull of the points (alpha "), std::string::npos)
        << built.out;
    const Result stored = render(slabh, {}, "stored.exr");
    ASSERT_EQ(stored.code, 0) << stored.err;
    EXPECT_NE(stored.out.find("Occupancy: the concave hull of the points, "), std::string::npos) << stored.out;
    const Result hull = render(slabh, {"--surface", "convex", "--level", "1"}, "hull.exr");
    ASSERT_EQ(hull.code, 0) << hull.err;
    EXPECT_NE(hull.out.find("Occupancy: the convex hull of the points, "), std::string::npos) << hull.out;
    EXPECT_EQ(runCli({"build", data, "--surface", "wobbly", "-o", slabh}).code, cli::kExitBadInput);
}

// Issue 17: the surface is part of what makes a picture. render --save-session records it, render SESSION uses
// it unless --surface overrides it, and bench-accuracy takes --surface as render does.
TEST(CliRender, Issue17SessionsRecordTheSurfaceAndBenchAccuracyTakesIt) {
    const auto dir = test::scratchDir();
    const std::string data = (dir / "cloud.vtu").string(), session = (dir / "cloud.slabcast").string();
    ASSERT_EQ(runCli({"generate", "--scene", "halos", "--points", "3000", "-o", data}).code, 0);
    const auto render = [&](const std::string& input, std::vector<std::string> options, const std::string& out) {
        std::vector<std::string> args = {"render", input, "--compositor", "cpu", "--size", "48x48", "-o",
                                         (dir / out).string()};
        args.insert(args.end(), options.begin(), options.end());
        return runCli(args);
    };
    const Result saved = render(data, {"--surface", "concave=0.5", "--save-session", session}, "a.png");
    ASSERT_EQ(saved.code, 0) << saved.err;
    const LoadedSession loaded = loadSession(session);
    EXPECT_EQ(loaded.session.surface, (SurfaceChoice{SurfaceChoice::Kind::Concave, 0.5}));
    const Result again = render(session, {}, "b.exr");
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_NE(again.out.find("Occupancy: the concave hull of the points (alpha 0.5), "), std::string::npos) << again.out;
    std::map<std::string, std::string> attributes;
    for (const auto& [k, v] : readExrInfo((dir / "b.exr").string()).attributes) attributes[k] = v;
    EXPECT_NE(attributes["slabcast.occupancy"].find("the concave hull of the points (alpha 0.5)"), std::string::npos);
    const Result overridden = render(session, {"--surface", "convex"}, "c.png");
    ASSERT_EQ(overridden.code, 0) << overridden.err;
    EXPECT_NE(overridden.out.find("Occupancy: the convex hull of the points, "), std::string::npos) << overridden.out;
    // A bad --surface beside a session is still an error, and the session's choice does not hide it.
    EXPECT_EQ(render(session, {"--surface", "round"}, "d.png").code, cli::kExitBadInput);

    const std::vector<std::string> bench = {"bench-accuracy", data, "--views", "1", "--levels", "1", "--slabs", "25",
                                            "--boundaries", "nearest", "--classifications", "fragment", "--size",
                                            "32x32", "-o", (dir / "acc").string()};
    std::vector<std::string> concave = bench;
    concave.insert(concave.end(), {"--surface", "concave=0.5"});
    const Result b = runCli(concave);
    ASSERT_EQ(b.code, 0) << b.err;
    EXPECT_NE(b.out.find("Occupancy: the concave hull of the points (alpha 0.5), "), std::string::npos) << b.out;
    const Result plain = runCli(bench);
    ASSERT_EQ(plain.code, 0) << plain.err;
    EXPECT_NE(plain.out.find("Occupancy: the convex hull of the points, "), std::string::npos) << plain.out;
    std::vector<std::string> bad = bench;
    bad.insert(bad.end(), {"--surface", "concave=wide"});
    const Result r = runCli(bad);
    EXPECT_EQ(r.code, cli::kExitBadInput);
    EXPECT_NE(r.err.find("--surface concave=ALPHA expects a number, got 'wide'"), std::string::npos) << r.err;
}

// The occupancy is on by default: data with cells gets the boundary of its cells (and a different picture
// from --occupancy off: the slabs trimmed to the data), a point cloud its convex hull; sessions keep the choice.
TEST(CliRender, OccupancyIsOnByDefaultAndUsesTheCellsBoundary) {
    const auto dir = test::scratchDir();
    const std::string data = (dir / "tets.vtu").string();
    ASSERT_EQ(runCli({"generate", "--scene", "halos", "--points", "3000", "--tets", "-o", data}).code, 0);
    const auto render = [&](const std::string& input, std::vector<std::string> options, const std::string& out) {
        std::vector<std::string> args = {"render", input, "--compositor", "cpu", "--size", "64x64", "--float",
                                         "-o", (dir / out).string()};
        args.insert(args.end(), options.begin(), options.end());
        return runCli(args);
    };
    const Result on = render(data, {"--save-session", (dir / "off.slabcast").string(), "--occupancy", "off"},
                             "off.exr");
    ASSERT_EQ(on.code, 0) << on.err;
    const Result byDefault = render(data, {}, "on.exr");
    ASSERT_EQ(byDefault.code, 0) << byDefault.err;
    EXPECT_NE(byDefault.out.find("Occupancy: the boundary of the cells, "), std::string::npos) << byDefault.out;
    EXPECT_NE(on.out.find("Occupancy: off (the paper's method)"), std::string::npos) << on.out;
    EXPECT_NE(readExr((dir / "on.exr").string()).pixels(), readExr((dir / "off.exr").string()).pixels());
    std::map<std::string, std::string> attributes;
    for (const auto& [k, v] : readExrInfo((dir / "on.exr").string()).attributes) attributes[k] = v;
    EXPECT_NE(attributes["slabcast.occupancy"].find("the boundary of the cells"), std::string::npos);
    // The session saved with it off renders with it off.
    const Result again = render((dir / "off.slabcast").string(), {}, "again.exr");
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_NE(again.out.find("Occupancy: off"), std::string::npos) << again.out;
    EXPECT_EQ(readExr((dir / "again.exr").string()).pixels(), readExr((dir / "off.exr").string()).pixels());
    const std::string demoSession = (dir / "demo.slabcast").string();
    const Result cloud = runCli({"render", "demo:halos", "--points", "3000", "--compositor", "cpu", "--size", "64x64",
                                 "--save-session", demoSession, "-o", (dir / "cloud.exr").string()});
    ASSERT_EQ(cloud.code, 0) << cloud.err;
    EXPECT_NE(cloud.out.find("Occupancy: the convex hull of the points, "), std::string::npos) << cloud.out;
    // A demo scene's session names the scene and its options, not a file of that name in the working folder.
    EXPECT_NE(test::readFileBytes(demoSession).find("\"demo:halos?points=3000&seed=1\""), std::string::npos);
    const Result demoAgain = runCli({"render", demoSession, "--compositor", "cpu", "-o",
                                     (dir / "cloud2.exr").string()});
    ASSERT_EQ(demoAgain.code, 0) << demoAgain.err;
    EXPECT_EQ(readExr((dir / "cloud2.exr").string()).pixels(), readExr((dir / "cloud.exr").string()).pixels());
}

// Under xvfb (make test) the default picks GL; the picture matches the CPU one.
TEST(CliRender, GlWhenADisplayIsThereMatchingCpu) {
    if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no display: the GL compositor cannot run";
    const auto dir = test::scratchDir();
    const std::string gl = (dir / "gl.exr").string(), cpu = (dir / "cpu.exr").string();
    const std::vector<std::string> common = {"render", "demo:halos", "--points", "8000", "--size", "80x60",
                                             "--field", "temperature", "--float"};
    std::vector<std::string> a = common, b = common;
    a.insert(a.end(), {"-o", gl});
    b.insert(b.end(), {"--compositor", "cpu", "-o", cpu});
    const Result rg = runCli(a);
    if (rg.out.find("with cpu") != std::string::npos) GTEST_SKIP() << "no GL context: " << rg.out;
    ASSERT_EQ(rg.code, 0) << rg.err;
    EXPECT_NE(rg.out.find("with gl"), std::string::npos) << rg.out;
    ASSERT_EQ(runCli(b).code, 0);
    EXPECT_LT(meanAbsDifference(readExr(gl), readExr(cpu)), 1e-4);
    // The same without the occupancy (a different picture, the same on both).
    a.insert(a.end() - 2, {"--occupancy", "off"});
    b.insert(b.end() - 2, {"--occupancy", "off"});
    ASSERT_EQ(runCli(a).code, 0);
    ASSERT_EQ(runCli(b).code, 0);
    EXPECT_LT(meanAbsDifference(readExr(gl), readExr(cpu)), 1e-4);
}

// Issue 20, defects 1 and 2: signed fields stay linear, the scale is always named, --linear forces it; the
// default field is the first that varies, and a constant one is warned about.
TEST(CliRender, Issue20ScaleIsNamedSignedFieldsStayLinearConstantFieldsWarn) {
    const auto dir = test::scratchDir();
    // "c" is constant, "p" is signed with positive values over 4.6 decades, "rho" positive over 4.6 decades.
    const auto csv = test::writeFile(dir / "signed.csv", "x,y,z,c,p,rho\n0,0,0,1,-5,1\n1,0,0,1,0.001,0.001\n"
                                                         "0,1,0,1,3,3\n0,0,1,1,10,10\n1,1,1,1,40,40\n");
    const std::string png = (dir / "a.png").string();
    const std::vector<std::string> base = {"render", csv.string(), "--compositor", "cpu", "--size", "16x16", "-o", png};
    auto with = [&](std::vector<std::string> extra) {
        std::vector<std::string> a = base;
        a.insert(a.end(), extra.begin(), extra.end());
        return runCli(a);
    };
    const Result def = with({});
    ASSERT_EQ(def.code, 0) << def.err;
    EXPECT_NE(def.out.find("field 'p'"), std::string::npos) << def.out; // not the constant "c"
    EXPECT_NE(def.out.find("Scale:    linear (values -5 .. 40, negatives included) by default"), std::string::npos)
        << def.out;
    EXPECT_EQ(def.out.find("warning"), std::string::npos) << def.out;
    const Result rho = with({"--field", "rho"});
    ASSERT_EQ(rho.code, 0) << rho.err;
    EXPECT_NE(rho.out.find("Scale:    log (values 0.001 .. 40, 4.6 decades) by default; --linear"), std::string::npos)
        << rho.out;
    const Result linear = with({"--field", "rho", "--linear"});
    ASSERT_EQ(linear.code, 0) << linear.err;
    EXPECT_NE(linear.out.find("Scale:    linear (values 0.001 .. 40, 4.6 decades), --linear"), std::string::npos)
        << linear.out;
    const Result log = with({"--log"});
    ASSERT_EQ(log.code, 0) << log.err;
    EXPECT_NE(log.out.find("Scale:    log (values -5 .. 40, negatives included); 1 values <= 0 map to the bottom of the range, --log"),
              std::string::npos)
        << log.out;
    EXPECT_EQ(with({"--log", "--linear"}).code, cli::kExitBadInput);
    const Result constant = with({"--field", "c"});
    ASSERT_EQ(constant.code, 0) << constant.err;
    EXPECT_NE(constant.out.find("warning: field 'c' is constant (1 everywhere): the picture shows nothing; fields "
                                "that vary: p, rho (--field NAME)"),
              std::string::npos)
        << constant.out;
    // The reference says the same.
    const Result ref = runCli({"reference", csv.string(), "--size", "16x16", "-o", png});
    ASSERT_EQ(ref.code, 0) << ref.err;
    EXPECT_NE(ref.out.find("Scale:    linear (values -5 .. 40"), std::string::npos) << ref.out;
}

TEST(CliBuild, BuildInfoAndRenderALevel) {
    const auto dir = test::scratchDir();
    const std::string vtu = (dir / "h.vtu").string(), slabh = (dir / "h.slabh").string();
    ASSERT_EQ(runCli({"generate", "--scene", "halos", "--points", "20000", "-o", vtu}).code, 0);
    const Result b = runCli({"build", vtu, "--min-points", "500", "-o", slabh});
    ASSERT_EQ(b.code, 0) << b.err;
    EXPECT_NE(b.out.find("Wrote "), std::string::npos);
    EXPECT_NE(b.out.find("ratio"), std::string::npos);
    const Result info = runCli({"info", slabh});
    ASSERT_EQ(info.code, 0) << info.err;
    EXPECT_NE(info.out.find("Slabcast hierarchy"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("0 (finest)  20,000 points"), std::string::npos) << info.out;
    const std::string exr = (dir / "l1.exr").string();
    const Result r = runCli({"render", slabh, "--level", "1", "--compositor", "cpu", "--size", "32x32", "-o", exr});
    ASSERT_EQ(r.code, 0) << r.err;
    std::map<std::string, std::string> a;
    for (const auto& [k, v] : readExrInfo(exr).attributes)
        a[k] = v;
    EXPECT_EQ(a["slabcast.level"], "1");
    EXPECT_EQ(runCli({"render", slabh, "--level", "9", "-o", exr}).code, cli::kExitBadInput);
    EXPECT_EQ(runCli({"render", vtu, "--level", "1", "-o", exr}).code, cli::kExitBadInput);
    EXPECT_EQ(runCli({"build", vtu}).code, cli::kExitBadInput);
    EXPECT_EQ(runCli({"build", (dir / "missing.vtu").string(), "-o", slabh}).code, cli::kExitBadInput);
    // A truncated hierarchy still opens, with a warning.
    const std::string bytes = test::readFileBytes(slabh);
    const auto cut = test::writeFile(dir / "cut.slabh", std::string_view(bytes).substr(0, bytes.size() * 2 / 3));
    const Result t = runCli({"info", cut.string()});
    EXPECT_EQ(t.code, 0) << t.err;
    EXPECT_NE(t.out.find("truncated"), std::string::npos) << t.out;
}

// Issue 20, defects 6 and 7: render --level 0 of a truncated .slabh drew level 1 and recorded level 0; info
// --json of a .slabh printed text, with two-digit ranges; the build table's columns ran together; "1 levels".
TEST(CliBuild, Issue20TruncatedHierarchyLevelsAreTheFilesAndInfoSpeaksJson) {
    const auto dir = test::scratchDir();
    const std::string vtu = (dir / "h.vtu").string(), slabh = (dir / "h.slabh").string();
    ASSERT_EQ(runCli({"generate", "--scene", "halos", "--points", "20000", "-o", vtu}).code, 0);
    const Result b = runCli({"build", vtu, "--min-points", "500", "-o", slabh});
    ASSERT_EQ(b.code, 0) << b.err;
    EXPECT_EQ(b.out.find("s0 B"), std::string::npos) << b.out;
    EXPECT_EQ(b.out.find("s1"), std::string::npos) << b.out; // "0.32 s1.2 MiB"
    EXPECT_NE(b.out.find(" s   "), std::string::npos) << b.out;
    const Result whole = runCli({"info", slabh});
    ASSERT_EQ(whole.code, 0) << whole.err;
    // Six significant digits, not two.
    EXPECT_TRUE(std::regex_search(whole.out, std::regex("\n  density +0\\.[0-9]{5,} \\.\\. [0-9]\\.[0-9]{5}e\\+0"))) << whole.out;
    const Result json = runCli({"info", slabh, "--json"});
    ASSERT_EQ(json.code, 0) << json.err;
    EXPECT_EQ(json.out.rfind("{\n", 0), 0u) << json.out;
    EXPECT_NE(json.out.find("\"levels\": 3,"), std::string::npos) << json.out;
    EXPECT_NE(json.out.find("\"level_points\": [20000, "), std::string::npos) << json.out;
    EXPECT_NE(json.out.find("{\"name\": \"density\", \"min\": 0.0"), std::string::npos) << json.out;

    const std::string bytes = test::readFileBytes(slabh);
    const auto cut = test::writeFile(dir / "cut.slabh", std::string_view(bytes).substr(0, bytes.size() * 2 / 3));
    const std::string exr = (dir / "l.exr").string();
    const Result r0 = runCli({"render", cut.string(), "--level", "0", "--compositor", "cpu", "--size", "16x16", "-o", exr});
    EXPECT_EQ(r0.code, cli::kExitBadInput);
    EXPECT_NE(r0.err.find("cut.slabh is truncated and holds only levels 1 to 2 (of 0 to 2)"), std::string::npos)
        << r0.err;
    EXPECT_FALSE(std::filesystem::exists(exr));
    const Result r1 = runCli({"render", cut.string(), "--level", "1", "--compositor", "cpu", "--size", "16x16", "-o", exr});
    ASSERT_EQ(r1.code, 0) << r1.err;
    std::map<std::string, std::string> a;
    for (const auto& [k, v] : readExrInfo(exr).attributes) a[k] = v;
    EXPECT_EQ(a["slabcast.level"], "1");
    const Result info = runCli({"info", cut.string()});
    ASSERT_EQ(info.code, 0) << info.err;
    EXPECT_NE(info.out.find("3 levels (2 present)"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("0 (finest)  missing"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("level 0 (the finest) is missing"), std::string::npos) << info.out;
    const Result cutJson = runCli({"info", cut.string(), "--json"});
    EXPECT_NE(cutJson.out.find("\"missing_finest\": 1,"), std::string::npos) << cutJson.out;
    EXPECT_NE(cutJson.out.find("\"level_points\": [null, "), std::string::npos) << cutJson.out;

    const std::string one = (dir / "one.slabh").string();
    const Result b1 = runCli({"build", vtu, "--min-points", "30000", "-o", one});
    ASSERT_EQ(b1.code, 0) << b1.err;
    EXPECT_NE(b1.out.find(": 1 level, "), std::string::npos) << b1.out;
    EXPECT_NE(runCli({"info", one}).out.find("(.slabh), 1 level (read"), std::string::npos);
}

TEST(CliSession, SavedSessionRendersTheIdenticalImageAndExports) {
    const auto dir = test::scratchDir();
    const std::string vtu = (dir / "h.vtu").string(), session = (dir / "view.slabcast").string();
    ASSERT_EQ(runCli({"generate", "--scene", "halos", "--points", "5000", "-o", vtu}).code, 0);
    const std::string first = (dir / "a.exr").string(), second = (dir / "b.exr").string();
    const Result r = runCli({"render", vtu, "--compositor", "cpu", "--size", "64x48", "--field", "temperature",
                             "--view", "+y", "--boundary", "nearest", "--slabs", "30", "--classification", "vertex",
                             "-o", first, "--save-session", session});
    ASSERT_EQ(r.code, 0) << r.err;
    const Result again = runCli({"render", session, "--compositor", "cpu", "-o", second});
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_EQ(test::readFileBytes(first), test::readFileBytes(second)) << "the session reproduces the frame";
    const Result e = runCli({"export-presets", session, "-o", (dir / "presets").string()});
    ASSERT_EQ(e.code, 0) << e.err;
    for (const char* f : {"view.json", "view.pvcc", "view.py", "view.ct", "view_visit.py", "view_ospray.json"})
        EXPECT_TRUE(std::filesystem::exists(dir / "presets" / f)) << f;
    EXPECT_EQ(runCli({"export-presets", session, "--to", "blender", "-o", (dir / "p").string()}).code,
              cli::kExitBadInput);

    // A corrupt or truncated session changes nothing and names the problem.
    const std::string text = test::readFileBytes(session);
    const auto cut = test::writeFile(dir / "cut.slabcast", std::string_view(text).substr(0, text.size() / 2));
    const Result bad = runCli({"render", cut.string(), "-o", (dir / "c.exr").string()});
    EXPECT_EQ(bad.code, cli::kExitBadInput);
    EXPECT_NE(bad.err.find("cut.slabcast"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "c.exr"));
    std::filesystem::remove(vtu);
    const Result moved = runCli({"render", session, "-o", (dir / "m.exr").string()});
    EXPECT_EQ(moved.code, cli::kExitBadInput);
    EXPECT_NE(moved.err.find("does not exist"), std::string::npos) << moved.err;
}
