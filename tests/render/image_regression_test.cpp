// SPDX-License-Identifier: BSD-3-Clause
// Image regression at 256x256 against the committed baselines in tests/render/baselines/ (half-float EXR,
// made by the CPU compositor and looked at by a person before committing). Metric: RMSE and maximum absolute
// difference over premultiplied RGBA. A missing baseline writes the output under Testing/Temporary/ and
// fails. The GL compositor is held to the same baselines when a display is there.
#include "demo/demo_scenes.h"
#include "io/exr_writer.h"
#include "io/volume_reader.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"
#include "render/gl_compositor.h"

#include <QGuiApplication>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

namespace slabcast {
namespace {

bool g_haveGl = false;

struct Difference {
    double rmse = 0.0, max = 0.0;
};

Difference difference(const ImageRgba& a, const ImageRgba& b) {
    if (a.width() != b.width() || a.height() != b.height()) return {1e30, 1e30};
    Difference d;
    double sum = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c) {
            const double e = double(a.pixels()[i][c]) - double(b.pixels()[i][c]);
            sum += e * e;
            d.max = std::max(d.max, std::abs(e));
        }
    d.rmse = std::sqrt(sum / (4.0 * double(a.pixelCount())));
    return d;
}

struct Scene {
    std::shared_ptr<const Volume> volume;
    std::size_t field = 0;
    TransferFunction tf;
    Camera camera;
    PipelineSettings pipeline;
    Classification classification = Classification::PerFragment;
};

ImageRgba renderWith(ImageCompositor& compositor, const Scene& s) {
    const auto table = std::make_shared<const TransferTable>(s.tf);
    FramePipeline pipeline;
    pipeline.setSettings(s.pipeline);
    pipeline.setVolume(s.volume, s.field);
    pipeline.setTransferTable(table);
    CompositorSettings cs = compositor.settings();
    cs.width = cs.height = 256;
    cs.classification = s.classification;
    compositor.setSettings(cs);
    compositor.setTransferTable(table);
    return renderFrame(pipeline, compositor, s.camera, 256, 256);
}

TransferFunction bands(const FieldStats& st, double unitDistance) {
    TransferFunction tf;
    tf.name = "regression bands";
    tf.colors = {{0.0, {0.05, 0.1, 0.8}}, {0.35, {0.1, 0.8, 0.9}}, {0.6, {0.95, 0.9, 0.3}}, {1.0, {0.9, 0.1, 0.05}}};
    tf.opacities = {{0.0, 0.0}, {0.25, 0.05}, {0.4, 0.7}, {0.45, 0.05}, {0.7, 0.2}, {1.0, 1.0}};
    tf.rangeMin = st.min;
    tf.rangeMax = st.max;
    tf.unitDistance = unitDistance;
    return tf;
}

Scene halos() {
    DemoOptions d;
    d.points = 20000;
    Scene s;
    s.volume = std::make_shared<const Volume>(generateDemoScene(d));
    s.field = 1; // temperature
    s.tf = bands(s.volume->fields[1].stats, s.volume->bounds().diagonal() / 20.0);
    s.camera = Camera::isometric(s.volume->bounds(), Projection::Perspective);
    s.pipeline.slicing.targetSlabCount = 60;
    return s;
}

Scene marschnerLobb() {
    DemoOptions d;
    d.scene = DemoScene::MarschnerLobb;
    d.points = 30000;
    Scene s;
    s.volume = std::make_shared<const Volume>(generateDemoScene(d));
    s.tf = bands(s.volume->fields[0].stats, s.volume->bounds().diagonal() / 10.0);
    s.camera = Camera::axisView(s.volume->bounds(), ViewAxis::MinusZ, Projection::Orthographic);
    s.pipeline.boundary = BoundaryMode::Nearest;
    s.pipeline.slicing.targetSlabCount = 60;
    s.classification = Classification::PerVertex;
    return s;
}

std::optional<Scene> bluntfin() {
    const std::filesystem::path path = std::filesystem::path(SLABCAST_SHARED_DATA) / "bluntfin/bluntfinxyz.bin";
    if (!std::filesystem::exists(path)) return std::nullopt;
    Scene s;
    s.volume = std::make_shared<const Volume>(readVolume(path));
    s.tf = bands(s.volume->fields[0].stats, s.volume->bounds().diagonal() / 15.0);
    s.camera = Camera::isometric(s.volume->bounds(), Projection::Perspective);
    s.pipeline.slicing.targetSlabCount = 60;
    return s;
}

// Compares `image` with the baseline `name`; writes the image for a person to look at when the baseline is
// missing or differs.
void expectBaseline(const std::string& name, const std::string& output, const ImageRgba& image, double rmse,
                    double max) {
    const std::filesystem::path baseline = std::filesystem::path(SLABCAST_BASELINES) / (name + ".exr");
    const std::filesystem::path out = std::filesystem::path(SLABCAST_OUTPUT) / (output + ".exr");
    std::filesystem::create_directories(out.parent_path());
    if (!std::filesystem::exists(baseline)) {
        writeExr(out, image);
        FAIL() << "no baseline " << baseline << "; wrote " << out << " to look at and commit";
    }
    const Difference d = difference(image, readExr(baseline));
    std::printf("  %s: RMSE %.2e, max %.2e against %s\n", name.c_str(), d.rmse, d.max, baseline.c_str());
    if (d.rmse > rmse || d.max > max) writeExr(out, image);
    EXPECT_LE(d.rmse, rmse) << "see " << out;
    EXPECT_LE(d.max, max) << "see " << out;
}

// Half-float baselines (3 decimal digits) and compiler differences: RMSE 1e-3, max 0.05.
constexpr double kRmse = 1e-3;
constexpr double kMax = 0.05;

void check(const std::string& name, const Scene& s) {
    CpuCompositor cpu;
    expectBaseline(name, name, renderWith(cpu, s), kRmse, kMax);
    if (g_haveGl) {
        GlCompositor gl;
        gl.initialize();
        expectBaseline(name, name + "_gl", renderWith(gl, s), kRmse, kMax);
    }
}

TEST(ImageRegression, HalosPerspectivePerFragmentHull) {
    check("halos_temperature", halos());
}

TEST(ImageRegression, MarschnerLobbOrthographicPerVertexNearest) {
    check("marschner_lobb", marschnerLobb());
}

TEST(ImageRegression, BluntfinPerspective) {
    const std::optional<Scene> s = bluntfin();
    if (!s) GTEST_SKIP() << "real data not found under " SLABCAST_SHARED_DATA;
    check("bluntfin_density", *s);
}

// Twice the slabs, the same picture: the opacity follows the distance, not the slicing. What remains is
// the sampling of the field by the mid-planes (each slab's mesh holds half the points), which moves
// features by a fraction of a slab: an RMSE of about 0.01 here. Without the thickness correction the total
// opacity would grow with the slab count; with it, it stays within 3%.
TEST(ImageRegression, TwiceTheSlabsGiveTheSameImage) {
    Scene s = halos();
    CpuCompositor cpu;
    const ImageRgba a = renderWith(cpu, s);
    s.pipeline.slicing.targetSlabCount = 120;
    const ImageRgba b = renderWith(cpu, s);
    const Difference d = difference(a, b);
    std::printf("  60 vs 120 slabs: RMSE %.2e, max %.2e\n", d.rmse, d.max);
    EXPECT_LT(d.rmse, 0.02);
    // Without the thickness correction every slab would keep its alpha: twice the slabs, far more opacity.
    double alphaA = 0.0, alphaB = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        alphaA += a.pixels()[i].w;
        alphaB += b.pixels()[i].w;
    }
    EXPECT_NEAR(alphaB / alphaA, 1.0, 0.03);
}

} // namespace
} // namespace slabcast

int main(int argc, char** argv) {
    std::unique_ptr<QGuiApplication> app;
    std::unique_ptr<slabcast::OffscreenGl> context;
    if (std::getenv("DISPLAY")) {
        app = std::make_unique<QGuiApplication>(argc, argv);
        context = std::make_unique<slabcast::OffscreenGl>();
        slabcast::g_haveGl = context->create();
    }
    std::printf("GL compositor %s\n", slabcast::g_haveGl ? "checked too" : "not available: CPU only");
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
