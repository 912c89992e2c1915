// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace slabcast {
namespace {

using test::scratchDir;
using test::writeFile;

struct Scene {
    std::shared_ptr<const Volume> volume;
    std::shared_ptr<const TransferTable> table;
    Camera camera;
};

Scene scene(Projection projection) {
    DemoOptions d;
    d.points = 20000;
    Scene s;
    s.volume = std::make_shared<const Volume>(generateDemoScene(d));
    const FieldStats& st = s.volume->fields[1].stats;
    TransferFunction tf = TransferFunction::ramp(st.min, st.max, 0.8);
    tf.unitDistance = s.volume->bounds().diagonal() / 30.0;
    s.table = std::make_shared<const TransferTable>(tf);
    s.camera = Camera::isometric(s.volume->bounds(), projection);
    return s;
}

double maxDifference(const ImageRgba& a, const ImageRgba& b) {
    if (a.width() != b.width() || a.height() != b.height()) return 1e30;
    double m = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c)
            m = std::max(m, double(std::abs(a.pixels()[i][c] - b.pixels()[i][c])));
    return m;
}

double meanDifference(const ImageRgba& a, const ImageRgba& b) {
    double sum = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c)
            sum += std::abs(a.pixels()[i][c] - b.pixels()[i][c]);
    return sum / (4.0 * double(a.pixelCount()));
}

TEST(FrameExport, TiledEqualsUntiled) {
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        const Scene s = scene(projection);
        FramePipeline pipeline;
        pipeline.setVolume(s.volume, 1);
        pipeline.setTransferTable(s.table);
        CpuCompositor cpu;
        cpu.setTransferTable(s.table);
        const ImageRgba whole = renderFrame(pipeline, cpu, s.camera, 203, 151);
        FrameTiling tiling;
        tiling.maxTileSide = 37;
        tiling.bandBytes = 203 * 16 * 50; // bands of 37 rows (the tile side is smaller than 50)
        int calls = 0, total = 0;
        const ImageRgba tiled =
            renderFrame(pipeline, cpu, s.camera, 203, 151, tiling, [&](int done, int all) {
                ++calls;
                total = all;
                EXPECT_EQ(done, calls);
            });
        EXPECT_EQ(total, 6 * 5); // ceil(203 / 37) columns, ceil(151 / 37) bands
        EXPECT_EQ(calls, total);
        // Rounding of the region transform may move a pixel centre lying exactly on an edge to the other
        // triangle: allow rare, small differences.
        EXPECT_LT(meanDifference(whole, tiled), 1e-6);
        EXPECT_LT(maxDifference(whole, tiled), 0.05);
        double alpha = 0.0;
        for (const glm::vec4& p : whole.pixels())
            alpha += p.w;
        EXPECT_GT(alpha / double(whole.pixelCount()), 0.02) << "the scene must show something";
        EXPECT_EQ(cpu.settings().width, CompositorSettings{}.width) << "settings restored";
    }
}

// Issue 19, bug 12: a frame of one tile reports its progress within the tile, back to front, and the picture
// is the same as without the report.
TEST(FrameExport, ReportsProgressWithinATile) {
    const Scene s = scene(Projection::Perspective);
    FramePipeline pipeline;
    pipeline.setVolume(s.volume, 1);
    CpuCompositor cpu;
    cpu.setTransferTable(s.table);
    const ImageRgba plain = renderFrame(pipeline, cpu, s.camera, 160, 120);
    std::vector<double> fractions;
    int tiles = 0;
    const ImageRgba reported = renderFrame(
        pipeline, cpu, s.camera, 160, 120, {}, [&](int, int) { ++tiles; }, {}, nullptr,
        [&](int done, int total, double f) {
            EXPECT_EQ(done, 0);
            EXPECT_EQ(total, 1);
            fractions.push_back(f);
        });
    EXPECT_EQ(tiles, 1);
    EXPECT_EQ(maxDifference(plain, reported), 0.0);
    ASSERT_GE(fractions.size(), 5u); // the start, a report per slab, the end
    EXPECT_EQ(fractions.front(), 0.0);
    EXPECT_EQ(fractions.back(), 1.0);
    for (std::size_t i = 1; i < fractions.size(); ++i) {
        EXPECT_GE(fractions[i], fractions[i - 1]) << i; // back to front
        EXPECT_LE(fractions[i], 1.0);
    }
    // Halfway through the slabs, somewhere in the middle of the depth range.
    const double middle = fractions[fractions.size() / 2];
    EXPECT_GT(middle, 0.1);
    EXPECT_LT(middle, 0.9);
    // An export reports too.
    fractions.clear();
    const FrameExportResult r = exportFrameExr(pipeline, cpu, s.camera, 160, 120, scratchDir() / "f.exr", {}, {}, {},
                                               {}, [&](int, int, double f) { fractions.push_back(f); });
    EXPECT_TRUE(r.complete);
    EXPECT_GE(fractions.size(), 5u);
}

TEST(FrameExport, StreamsTheFrameToExrBandByBand) {
    const Scene s = scene(Projection::Perspective);
    FramePipeline pipeline;
    pipeline.setVolume(s.volume, 1);
    CpuCompositor cpu;
    cpu.setTransferTable(s.table);
    const ImageRgba whole = renderFrame(pipeline, cpu, s.camera, 160, 120);
    const std::filesystem::path path = scratchDir() / "frame.exr";
    ExrWriteOptions exr;
    exr.pixelType = ExrPixelType::Float;
    exr.attributes = {{"slabcast:camera", "test"}};
    FrameTiling tiling;
    tiling.bandBytes = 160 * 16 * 7; // 7 rows per band
    const FrameExportResult r = exportFrameExr(pipeline, cpu, s.camera, 160, 120, path, exr, tiling);
    EXPECT_TRUE(r.complete);
    EXPECT_EQ(r.tiles, 18);
    const ImageRgba back = readExr(path);
    EXPECT_LT(meanDifference(whole, back), 1e-6);
    EXPECT_EQ(readExrInfo(path).attributes.size(), 1u);
}

TEST(FrameExport, StopWritesNothingAndKeepsThePreviousFile) {
    const Scene s = scene(Projection::Orthographic);
    FramePipeline pipeline;
    pipeline.setVolume(s.volume, 1);
    CpuCompositor cpu;
    cpu.setTransferTable(s.table);
    const std::filesystem::path dir = scratchDir();
    const std::filesystem::path path = dir / "frame.exr";
    writeFile(path, "previous");
    std::stop_source stop;
    FrameTiling tiling;
    tiling.maxTileSide = 20;
    const FrameExportResult r = exportFrameExr(pipeline, cpu, s.camera, 100, 100, path, {}, tiling,
                                               [&](int done, int) {
                                                   if (done == 3) stop.request_stop();
                                               },
                                               stop.get_token());
    EXPECT_FALSE(r.complete);
    EXPECT_EQ(r.tiles, 3);
    EXPECT_EQ(std::filesystem::file_size(path), 8u);
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
        ++files;
    EXPECT_EQ(files, 1u) << "no temporary file left behind";
    EXPECT_TRUE(renderFrame(pipeline, cpu, s.camera, 50, 50, tiling, {}, stop.get_token()).empty());
}

TEST(FrameExport, RejectsBadSizes) {
    const Scene s = scene(Projection::Orthographic);
    FramePipeline pipeline;
    pipeline.setVolume(s.volume);
    CpuCompositor cpu;
    cpu.setTransferTable(s.table);
    EXPECT_THROW(exportFrameExr(pipeline, cpu, s.camera, 0, 10, scratchDir() / "x.exr"),
                 RangeError);
    EXPECT_THROW(renderFrame(pipeline, cpu, s.camera, 70000, 10), RangeError);
    CompositorSettings bad;
    bad.frameWidth = 100;
    bad.frameHeight = 100;
    bad.regionX = 90;
    bad.width = 20;
    EXPECT_THROW(bad.validate(), RangeError);
}

} // namespace
} // namespace slabcast
