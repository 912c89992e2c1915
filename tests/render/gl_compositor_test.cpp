// SPDX-License-Identifier: BSD-3-Clause
// The OpenGL compositor against closed forms and against the CPU compositor. Needs a display (make test runs
// it under xvfb-run with QT_QPA_PLATFORM=xcb); exits 77 (skipped) when no OpenGL 3.3 context can be made.
#include "data/boundary_surface.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
#include "render/gl_compositor.h"
#include "test_blocks.h"

#include <QGuiApplication>
#include <QOpenGLContext>
#include <QOpenGLFunctions>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <random>
#include <vector>

namespace slabcast {
namespace {

struct ImageDifference {
    double rmse = 0.0; ///< over all channels
    double max = 0.0;
};

ImageDifference difference(const ImageRgba& a, const ImageRgba& b) {
    ImageDifference d;
    if (a.width() != b.width() || a.height() != b.height()) return {1e30, 1e30};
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

double meanAlpha(const ImageRgba& image) {
    double sum = 0.0;
    for (const glm::vec4& p : image.pixels())
        sum += p.w;
    return sum / double(image.pixelCount());
}

// One slab of two triangles covering the whole view.
class UniformSlab {
  public:
    UniformSlab(float value, double thickness) : m_value(value), m_thickness(thickness) {}
    void drawInto(SlabConsumer& consumer, const Camera& camera, double planeZ) const {
        FrameInfo info;
        info.camera = camera;
        info.view = camera.viewMatrix();
        info.bounds = Bounds{glm::dvec3(-10.0), glm::dvec3(10.0)};
        consumer.beginFrame(info);
        const std::vector<glm::vec2> positions = {{-100, -100}, {100, -100}, {100, 100}, {-100, 100}};
        const std::vector<float> values(4, m_value);
        const std::vector<std::uint32_t> triangles = {0, 1, 2, 0, 2, 3};
        MeshedSlab s;
        s.planeZ = planeZ;
        s.zFar = planeZ - 0.5 * m_thickness;
        s.zNear = planeZ + 0.5 * m_thickness;
        s.thickness = m_thickness;
        s.positions = positions;
        s.values = values;
        s.triangles = triangles;
        consumer.consumeSlab(s);
        consumer.endFrame(true);
    }

  private:
    float m_value;
    double m_thickness;
};

class GlCompositorTest : public ::testing::Test {
  protected:
    void SetUp() override {
        m_gl = std::make_unique<GlCompositor>();
        m_gl->initialize();
    }
    std::unique_ptr<GlCompositor> m_gl;
};

TEST_F(GlCompositorTest, UniformSlabMatchesTheClosedForm) {
    TransferFunction tf = TransferFunction::ramp(0.0, 1.0, 1.0);
    tf.unitDistance = 2.0;
    const auto table = std::make_shared<const TransferTable>(tf);
    m_gl->setTransferTable(table);
    CompositorSettings s;
    s.width = 64;
    s.height = 48;
    m_gl->setSettings(s);
    Camera camera;
    camera.projection = Projection::Orthographic;
    camera.eye = {0, 0, 5};
    camera.parallelScale = 2.0;
    const double thickness = 0.7;
    UniformSlab(0.5f, thickness).drawInto(*m_gl, camera, -5.0);
    const ImageRgba image = m_gl->image();
    const double expected = 1.0 - std::exp(-0.5 / 2.0 * thickness);
    for (const glm::vec4& p : image.pixels()) {
        ASSERT_NEAR(p.w, expected, 1e-5);
        ASSERT_NEAR(p.x, (0.2 + 0.8 * 0.5) * expected, 1e-5); // ramp colour 0.2..1 at t = 0.5, premultiplied
    }
    // Perspective: the off-axis rays cross more of the slab.
    camera.projection = Projection::Perspective;
    camera.viewAngle = 60.0;
    UniformSlab(0.5f, thickness).drawInto(*m_gl, camera, -5.0);
    const ImageRgba persp = m_gl->image();
    EXPECT_NEAR(persp.at(32, 24).w, expected, 2e-3);
    EXPECT_GT(persp.at(0, 0).w, persp.at(32, 24).w * 1.1);
}

// Double buffering and resumeFrame: a frame composited in two parts, with other GL work (another framebuffer,
// viewport, blend state, texture and program unbound) in between, equals the one-pass composite, and texture()
// / image() keep the previous complete frame until endFrame.
TEST_F(GlCompositorTest, ResumedFrameEqualsOnePassAndTextureStaysComplete) {
    const auto table = std::make_shared<const TransferTable>(TransferFunction::ramp(0.0, 1.0, 1.0));
    m_gl->setTransferTable(table);
    CompositorSettings s;
    s.width = 40;
    s.height = 30;
    m_gl->setSettings(s);
    Camera camera;
    camera.projection = Projection::Perspective;
    camera.eye = {0, 0, 5};
    FrameInfo info;
    info.camera = camera;
    info.view = camera.viewMatrix();
    info.bounds = Bounds{glm::dvec3(-10.0), glm::dvec3(10.0)};
    std::mt19937 rng(7);
    const auto unit = [&] { return double(rng() - rng.min()) / double(rng.max() - rng.min()); };
    struct Part {
        std::vector<glm::vec2> positions;
        std::vector<float> values;
        std::vector<std::uint32_t> triangles;
        double planeZ;
    };
    std::vector<Part> parts;
    for (int i = 0; i < 8; ++i) { // back to front, random triangles of random values
        Part p;
        p.planeZ = -9.0 + i;
        for (int t = 0; t < 6; ++t) {
            for (int v = 0; v < 3; ++v) {
                p.positions.push_back({float(8.0 * unit() - 4.0), float(8.0 * unit() - 4.0)});
                p.values.push_back(float(unit()));
                p.triangles.push_back(std::uint32_t(p.triangles.size()));
            }
        }
        parts.push_back(std::move(p));
    }
    const auto consume = [&](std::size_t from, std::size_t to) {
        for (std::size_t i = from; i < to; ++i) {
            MeshedSlab slab;
            slab.planeZ = parts[i].planeZ;
            slab.zFar = slab.planeZ - 0.5;
            slab.zNear = slab.planeZ + 0.5;
            slab.thickness = 1.0;
            slab.positions = parts[i].positions;
            slab.values = parts[i].values;
            slab.triangles = parts[i].triangles;
            m_gl->consumeSlab(slab);
        }
    };
    EXPECT_EQ(m_gl->texture(), 0u); // nothing complete yet
    EXPECT_THROW(m_gl->resumeFrame(), Error);
    m_gl->beginFrame(info);
    consume(0, parts.size());
    m_gl->endFrame(true);
    const ImageRgba onePass = m_gl->image();
    const unsigned int onePassTexture = m_gl->texture();
    ASSERT_NE(onePassTexture, 0u);
    ASSERT_GT(meanAlpha(onePass), 0.01);

    // Begin a different frame (first half only) that leaves the previous complete one in place.
    m_gl->beginFrame(info);
    consume(0, parts.size() / 2);
    EXPECT_TRUE(m_gl->frameOpen());
    EXPECT_EQ(m_gl->texture(), onePassTexture);
    EXPECT_EQ(difference(m_gl->image(), onePass).max, 0.0);
    // Other GL work, as a QOpenGLWidget's paint would do.
    auto* f = QOpenGLContext::currentContext()->functions();
    f->glBindFramebuffer(GL_FRAMEBUFFER, QOpenGLContext::currentContext()->defaultFramebufferObject());
    f->glViewport(0, 0, 3, 2);
    f->glDisable(GL_BLEND);
    f->glEnable(GL_DEPTH_TEST);
    f->glBindTexture(GL_TEXTURE_2D, 0);
    f->glUseProgram(0);
    m_gl->resumeFrame();
    consume(parts.size() / 2, parts.size());
    m_gl->endFrame(true);
    EXPECT_FALSE(m_gl->frameOpen());
    EXPECT_NE(m_gl->texture(), onePassTexture); // swapped: the other buffer holds the new frame
    const ImageDifference d = difference(m_gl->image(), onePass);
    EXPECT_LT(d.max, 1e-6);
    // Without resumeFrame the second half would be drawn elsewhere (the check can fail): the images differ.
    m_gl->beginFrame(info);
    consume(0, parts.size() / 2);
    f->glBindFramebuffer(GL_FRAMEBUFFER, QOpenGLContext::currentContext()->defaultFramebufferObject());
    f->glUseProgram(0);
    m_gl->endFrame(true);
    EXPECT_GT(difference(m_gl->image(), onePass).max, 1e-3);
}

TEST_F(GlCompositorTest, RejectsFramesBeyondTheGlLimit) {
    CompositorSettings s;
    s.width = m_gl->maxFramebufferSize() + 1;
    s.height = 16;
    EXPECT_THROW(m_gl->setSettings(s), RangeError);
}

// Renders `volume` through the pipeline with both compositors and compares them.
void expectGlMatchesCpu(GlCompositor& gl, const std::shared_ptr<const Volume>& volume, std::size_t field,
                        BoundaryMode mode,
                        Classification classification, Projection projection, double rmseTolerance,
                        double maxTolerance) {
    const FieldStats& st = volume->fields[field].stats;
    TransferFunction tf;
    tf.colors = {{0.0, {0.1, 0.2, 0.9}}, {0.5, {0.9, 0.9, 0.9}}, {1.0, {0.9, 0.2, 0.1}}};
    tf.opacities = {{0.0, 0.0}, {0.2, 0.05}, {0.5, 0.6}, {0.55, 0.0}, {0.8, 0.9}, {1.0, 1.0}};
    tf.rangeMin = st.min;
    tf.rangeMax = st.max;
    tf.unitDistance = volume->bounds().diagonal() / 50.0;
    const auto table = std::make_shared<const TransferTable>(tf);

    FramePipeline pipeline;
    pipeline.setVolume(volume, field);
    PipelineSettings ps;
    ps.boundary = mode;
    ps.slicing.targetSlabCount = 40;
    pipeline.setSettings(ps);
    pipeline.setTransferTable(table);
    CompositorSettings cs;
    cs.width = 200;
    cs.height = 150;
    cs.classification = classification;
    CpuCompositor cpu(cs);
    cpu.setTransferTable(table);
    gl.setSettings(cs);
    gl.setTransferTable(table);
    const Camera camera = Camera::isometric(volume->bounds(), projection);
    pipeline.render(camera, cpu);
    pipeline.render(camera, gl); // re-uses the meshes: the same slabs for both
    const ImageRgba g = gl.image();
    const ImageDifference d = difference(g, cpu.image());
    std::printf("  GL vs CPU (%s, mode %d, class %d, proj %d): RMSE %.2e, max %.2e, mean alpha %.3f\n",
                volume->sourcePath.c_str(), int(mode), int(classification), int(projection), d.rmse, d.max,
                meanAlpha(g));
    EXPECT_GT(meanAlpha(g), 0.02) << "the test scene must draw something";
    EXPECT_LT(d.rmse, rmseTolerance);
    EXPECT_LT(d.max, maxTolerance);
}

TEST_F(GlCompositorTest, MatchesTheCpuCompositorOnADemoScene) {
    DemoOptions d;
    d.points = 20000;
    const auto volume = std::make_shared<const Volume>(generateDemoScene(d));
    for (BoundaryMode mode : {BoundaryMode::Nearest, BoundaryMode::Transparent, BoundaryMode::Hull})
        for (Classification c : {Classification::PerFragment, Classification::PerVertex})
            for (Projection p : {Projection::Orthographic, Projection::Perspective})
                expectGlMatchesCpu(*m_gl, volume, 1, mode, c, p, 2e-4, 0.03); // temperature
}

TEST_F(GlCompositorTest, MatchesTheCpuCompositorOnBluntfin) {
    const std::filesystem::path path = std::filesystem::path(SLABCAST_SHARED_DATA) / "bluntfin/bluntfinxyz.bin";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data not found: " << path;
    const auto volume = std::make_shared<const Volume>(readVolume(path));
    for (Classification c : {Classification::PerFragment, Classification::PerVertex})
        expectGlMatchesCpu(*m_gl, volume, 0, BoundaryMode::Hull, c, Projection::Perspective, 2e-4, 0.03);
}

TEST_F(GlCompositorTest, WireframesAreOpaqueAndHiddenBehindNothing) {
    TransferFunction tf = TransferFunction::ramp(0.0, 1.0, 0.0); // a fully transparent volume
    m_gl->setTransferTable(std::make_shared<const TransferTable>(tf));
    CompositorSettings s;
    s.width = 128;
    s.height = 128;
    m_gl->setSettings(s);
    m_gl->setWireframes(true, false);
    Camera camera = Camera::isometric(Bounds{glm::dvec3(-10.0), glm::dvec3(10.0)}, Projection::Orthographic);
    UniformSlab(0.5f, 1.0).drawInto(*m_gl, camera, -camera.distance());
    const ImageRgba image = m_gl->image();
    std::size_t opaque = 0;
    for (const glm::vec4& p : image.pixels())
        opaque += p.w == 1.0f;
    EXPECT_GT(opaque, 200u);
    m_gl->setWireframes(false, false);
    UniformSlab(0.5f, 1.0).drawInto(*m_gl, camera, -camera.distance());
    EXPECT_EQ(meanAlpha(m_gl->image()), 0.0);
}

// The CPU compositor draws the same wireframes: the same pixels, give or take the line rasterization rule
// at a few steps, and both let a slab in front cover a line and a line in front hide a slab.
TEST_F(GlCompositorTest, WireframesAgreeWithTheCpuCompositor) {
    DemoOptions d;
    d.points = 10000;
    const auto volume = std::make_shared<const Volume>(generateDemoScene(d));
    const FieldStats& st = volume->fields[1].stats;
    TransferFunction tf = TransferFunction::ramp(st.min, st.max, 1.0);
    tf.unitDistance = volume->bounds().diagonal() / 5.0;
    const auto table = std::make_shared<const TransferTable>(tf);
    FramePipeline pipeline;
    PipelineSettings ps;
    const Bounds b = volume->bounds();
    ps.clipBox = Bounds{b.min + 0.2 * b.size(), b.max - 0.2 * b.size()};
    pipeline.setSettings(ps);
    pipeline.setVolume(volume, 1);
    pipeline.setTransferTable(table);
    CompositorSettings cs;
    cs.width = 160;
    cs.height = 120;
    CpuCompositor cpu(cs);
    cpu.setTransferTable(table);
    cpu.setWireframes(true, true);
    m_gl->setSettings(cs);
    m_gl->setTransferTable(table);
    m_gl->setWireframes(true, true);
    const Camera camera = Camera::isometric(b, Projection::Perspective);
    pipeline.render(camera, cpu);
    pipeline.render(camera, *m_gl);
    const ImageRgba g = m_gl->image();
    const ImageRgba c = cpu.image();
    cpu.setWireframes(false, false);
    m_gl->setWireframes(false, false);
    pipeline.render(camera, cpu);
    pipeline.render(camera, *m_gl);
    const ImageRgba g0 = m_gl->image();
    const ImageRgba c0 = cpu.image();
    m_gl->setWireframes(false, false);
    // The pixels each compositor's lines changed.
    std::size_t gl = 0, both = 0, cpuOnly = 0;
    std::vector<char> mask(g.pixelCount(), 0);
    for (std::size_t i = 0; i < g.pixelCount(); ++i) {
        const bool inGl = g.pixels()[i] != g0.pixels()[i], inCpu = c.pixels()[i] != c0.pixels()[i];
        gl += inGl;
        both += inGl && inCpu;
        cpuOnly += inCpu && !inGl;
        mask[i] = inGl || inCpu;
    }
    std::printf("  wireframe pixels: GL %zu, both %zu, CPU only %zu\n", gl, both, cpuOnly);
    EXPECT_GT(gl, 300u);
    EXPECT_GT(double(both), 0.75 * double(gl));
    EXPECT_LT(double(cpuOnly), 0.25 * double(gl));
    // Away from the lines and their neighbours the images agree as without lines.
    double sum = 0.0;
    std::size_t count = 0;
    for (int row = 1; row + 1 < g.height(); ++row)
        for (int col = 1; col + 1 < g.width(); ++col) {
            bool nearLine = false;
            for (int dr = -1; dr <= 1; ++dr)
                for (int dc = -1; dc <= 1; ++dc)
                    nearLine |= mask[std::size_t(row + dr) * std::size_t(g.width()) + std::size_t(col + dc)] != 0;
            if (nearLine) continue;
            for (int k = 0; k < 4; ++k) {
                const double e = g.at(col, row)[k] - c.at(col, row)[k];
                sum += e * e;
            }
            ++count;
        }
    EXPECT_GT(count, g.pixelCount() / 2);
    EXPECT_LT(std::sqrt(sum / (4.0 * double(count))), 1e-3);
}


// Occupancy: the GL compositor's depth peeling gives the CPU compositor's exact crossing lists, so both draw
// the same picture of shapes whose slab meshes cover what is not data (a ring's hole, a notch, the gap between
// two blocks, a clip box), in both projections and classifications.
struct OccupancyCase {
    const char* name;
    std::shared_ptr<const Volume> volume;
    Camera camera;
    std::optional<Bounds> clipBox;
};

ImageDifference occupancyGlAgainstCpu(GlCompositor& gl, const OccupancyCase& c, Classification classification,
                                      OccupancyStats* glStats = nullptr) {
    const auto table = std::make_shared<const TransferTable>(test::constantTf(0.8));
    FramePipeline pipeline;
    PipelineSettings ps;
    ps.boundary = BoundaryMode::Nearest;
    ps.clipBox = c.clipBox;
    pipeline.setSettings(ps);
    pipeline.setVolume(c.volume);
    pipeline.setTransferTable(table);
    CompositorSettings cs;
    cs.width = 120;
    cs.height = 96;
    cs.classification = classification;
    CpuCompositor cpu(cs);
    cpu.setTransferTable(table);
    gl.setSettings(cs);
    gl.setTransferTable(table);
    const auto surface = std::make_shared<const BoundarySurface>(boundaryOf(*c.volume));
    cpu.setBoundary(surface);
    gl.setBoundary(surface);
    pipeline.render(c.camera, cpu);
    pipeline.render(c.camera, gl);
    if (glStats) *glStats = gl.occupancyStats();
    const ImageRgba g = gl.image();
    EXPECT_GT(meanAlpha(g), 0.02) << c.name << ": the test scene must draw something (mean alpha " << meanAlpha(g)
                                  << ")";
    const ImageDifference d = difference(g, cpu.image());
    std::printf("  occupancy GL (%s) vs CPU, %s (class %d): RMSE %.2e, max %.2e, %d layers\n",
                gl.occupancySource() == GlCompositor::OccupancySource::Cpu ? "CPU crossings" : "peeled", c.name,
                int(classification), d.rmse, d.max, gl.occupancyStats().layers);
    gl.setBoundary(nullptr);
    return d;
}

std::vector<OccupancyCase> occupancyCases() {
    const auto none = [](int, int, int) { return false; };
    const auto ring = test::block(4, glm::dvec3(3.0, 3.0, 1.0), [](int i, int j, int) { return i == 1 && j == 1; });
    const auto twoBlocks = test::block(6, glm::dvec3(5.0, 1.0, 1.0), [](int i, int, int) { return i >= 1 && i <= 3; });
    const auto lShape = test::block(5, glm::dvec3(2.0), [](int i, int j, int) { return i >= 2 && j >= 2; });
    const auto threeBlocks = test::block(8, glm::dvec3(3.5, 1.0, 1.0), [](int i, int, int) { return i % 3 != 0; });
    const auto cube = test::block(7, glm::dvec3(2.0), none);
    Bounds box;
    box.extend(glm::dvec3(-1.0, 0.3, -1.0));
    box.extend(glm::dvec3(3.0, 3.0, 1.0));
    return {
        {"ring along its axis, orthographic", ring,
         Camera::axisView(ring->bounds(), ViewAxis::MinusZ, Projection::Orthographic), {}},
        {"ring along its axis, perspective", ring,
         Camera::axisView(ring->bounds(), ViewAxis::MinusZ, Projection::Perspective), {}},
        {"ring, isometric", ring, Camera::isometric(ring->bounds(), Projection::Perspective), {}},
        {"two blocks, one behind the other", twoBlocks,
         Camera::axisView(twoBlocks->bounds(), ViewAxis::MinusX, Projection::Orthographic), {}},
        {"three blocks, one behind the other (six layers: two texels)", threeBlocks,
         Camera::axisView(threeBlocks->bounds(), ViewAxis::MinusX, Projection::Perspective), {}},
        {"L shape, into the notch", lShape, Camera::isometric(lShape->bounds(), Projection::Perspective), {}},
        {"clipped block, perspective", cube, Camera::isometric(cube->bounds(), Projection::Perspective), box},
        {"clipped block, orthographic", cube, Camera::isometric(cube->bounds(), Projection::Orthographic), box},
    };
}

// Both sources of the occupancy's layers: the GPU's depth peeling and the CPU compositor's crossings (Auto takes
// the latter on llvmpipe).
constexpr GlCompositor::OccupancySource kOccupancySources[] = {GlCompositor::OccupancySource::GpuPeeling,
                                                              GlCompositor::OccupancySource::Cpu};

TEST_F(GlCompositorTest, OccupancyMatchesTheCpuCompositorOnShapes) {
    for (const auto source : kOccupancySources) {
        m_gl->setOccupancySource(source);
        for (const OccupancyCase& c : occupancyCases())
            for (Classification classification : {Classification::PerFragment, Classification::PerVertex}) {
                OccupancyStats stats;
                const ImageDifference d = occupancyGlAgainstCpu(*m_gl, c, classification, &stats);
                EXPECT_TRUE(stats.on) << c.name;
                EXPECT_EQ(stats.overflowPixels, 0u) << c.name;
                EXPECT_LT(d.rmse, 5e-4) << c.name;
                EXPECT_LT(d.max, 0.05) << c.name;
            }
    }
    m_gl->setOccupancySource(GlCompositor::OccupancySource::Auto);
}

TEST_F(GlCompositorTest, OccupancyBeyondTheLayerCapKeepsWholeSlabsAndCountsThePixels) {
    const OccupancyCase ring = occupancyCases()[2]; // isometric: rays through the ring cross it four times
    for (const auto source : kOccupancySources) {
        m_gl->setOccupancySource(source);
        OccupancyStats stats;
        occupancyGlAgainstCpu(*m_gl, ring, Classification::PerFragment, &stats);
        EXPECT_EQ(stats.layers, 4);
        EXPECT_EQ(stats.overflowPixels, 0u);
        EXPECT_THROW(m_gl->setMaxBoundaryLayers(1), RangeError);
        m_gl->setMaxBoundaryLayers(2);
        const ImageDifference capped = occupancyGlAgainstCpu(*m_gl, ring, Classification::PerFragment, &stats);
        EXPECT_EQ(stats.layers, 2);
        EXPECT_GT(stats.overflowPixels, 100u);
        EXPECT_GT(capped.max, 0.05) << "the pixels beyond the cap keep whole slabs";
        m_gl->setMaxBoundaryLayers(32);
    }
    m_gl->setOccupancySource(GlCompositor::OccupancySource::Auto);
}

// The two sources give the same pixels beyond the cap: they count the same overflow pixels.
TEST_F(GlCompositorTest, OccupancySourcesAgreeBeyondTheLayerCap) {
    const OccupancyCase ring = occupancyCases()[2];
    m_gl->setMaxBoundaryLayers(2);
    OccupancyStats peeled, cpu;
    m_gl->setOccupancySource(GlCompositor::OccupancySource::GpuPeeling);
    occupancyGlAgainstCpu(*m_gl, ring, Classification::PerFragment, &peeled);
    m_gl->setOccupancySource(GlCompositor::OccupancySource::Cpu);
    occupancyGlAgainstCpu(*m_gl, ring, Classification::PerFragment, &cpu);
    EXPECT_EQ(peeled.layers, cpu.layers);
    EXPECT_NEAR(double(peeled.overflowPixels), double(cpu.overflowPixels), 0.02 * double(cpu.overflowPixels) + 4.0);
    m_gl->setMaxBoundaryLayers(32);
    m_gl->setOccupancySource(GlCompositor::OccupancySource::Auto);
}

TEST_F(GlCompositorTest, OccupancyMatchesTheCpuCompositorOnBluntfinAndAPointCloud) {
    DemoOptions demo;
    demo.points = 20000;
    const auto cloud = std::make_shared<const Volume>(generateDemoScene(demo));
    // From outside the hull's bounds one pass finds the nearest and the farthest crossing; from inside them the
    // general peeling runs (the near plane may cut the hull).
    Camera inside = Camera::isometric(cloud->bounds(), Projection::Perspective);
    inside.eye = cloud->bounds().centre() + 0.3 * (inside.eye - cloud->bounds().centre()) / inside.distance();
    std::vector<OccupancyCase> cases = {
        {"demo point cloud (convex hull, one pass)", cloud, Camera::isometric(cloud->bounds(), Projection::Perspective), {}},
        {"demo point cloud, orthographic (one pass)", cloud, Camera::isometric(cloud->bounds(), Projection::Orthographic), {}},
        {"demo point cloud, the eye inside (peeled)", cloud, inside, {}}};
    const std::filesystem::path path = std::filesystem::path(SLABCAST_SHARED_DATA) / "bluntfin/bluntfin_tets.vtu";
    if (std::filesystem::exists(path)) {
        const auto bluntfin = std::make_shared<const Volume>(readVolume(path));
        cases.push_back({"bluntfin tetrahedra", bluntfin, Camera::isometric(bluntfin->bounds(), Projection::Perspective),
                         {}});
    } else {
        std::printf("  real data not found: %s\n", path.c_str());
    }
    for (const auto source : kOccupancySources) {
        m_gl->setOccupancySource(source);
        for (const OccupancyCase& c : cases) {
            const ImageDifference d = occupancyGlAgainstCpu(*m_gl, c, Classification::PerFragment);
            EXPECT_LT(d.rmse, 5e-4) << c.name;
            EXPECT_LT(d.max, 0.05) << c.name;
        }
    }
    m_gl->setOccupancySource(GlCompositor::OccupancySource::Auto);
}

} // namespace
} // namespace slabcast

int main(int argc, char** argv) {
    QGuiApplication app(argc, argv);
    slabcast::OffscreenGl context;
    if (!context.create()) {
        std::printf("skipped: %s\n", context.reason().c_str());
        return 77;
    }
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
