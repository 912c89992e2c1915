// SPDX-License-Identifier: BSD-3-Clause
// Tests of ImageRgba and the CPU tile compositor.
#include "render/cpu_compositor.h"

#include "data/error.h"
#include "model/transfer_function.h"
#include "pipeline/slab_mesher.h"
#include "render/image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <utility>
#include <vector>

namespace slabcast {
namespace {

double unit(std::mt19937& rng) { return static_cast<double>(rng()) / 4294967296.0; }

// A frame looking along -z from (0, 0, 10) at the origin; slab coordinates are relative to view-space
// (0, 0, -10), so planeZ = 0 is the plane through the centre.
struct Scene {
    int width = 16, height = 16;
    Camera camera;
    FrameInfo frame;

    Scene(int w, int h, Projection projection, double viewAngle = 90.0) : width(w), height(h) {
        camera.eye = {0, 0, 10};
        camera.centre = {0, 0, 0};
        camera.up = {0, 1, 0};
        camera.projection = projection;
        camera.viewAngle = viewAngle;
        camera.parallelScale = 1.0;
        frame.camera = camera;
        frame.view = camera.viewMatrix();
        frame.origin = {0, 0, -10};
        frame.depth = {1.0, 30.0};
    }
    double aspect() const { return double(width) / double(height); }
    // Slab coordinates of the point at pixel coordinates (sx, sy) (top-left corner = (0, 0)) on planeZ.
    glm::vec2 slabPoint(double sx, double sy, double planeZ = 0.0) const {
        const double nx = 2.0 * sx / width - 1.0, ny = 1.0 - 2.0 * sy / height;
        if (camera.projection == Projection::Orthographic)
            return {float(nx * aspect()), float(ny)};
        const double depth = 10.0 - planeZ, t = std::tan(camera.viewAngle * M_PI / 360.0);
        return {float(nx * depth * t * aspect()), float(ny * depth * t)};
    }
    // 1 / cos of the angle of pixel (col, row)'s ray to the view axis.
    double lengthFactor(int col, int row) const {
        if (camera.projection == Projection::Orthographic) return 1.0;
        const double t = std::tan(camera.viewAngle * M_PI / 360.0);
        const double tx = (2.0 * (col + 0.5) / width - 1.0) * t * aspect(), ty = (1.0 - 2.0 * (row + 0.5) / height) * t;
        return std::sqrt(1.0 + tx * tx + ty * ty);
    }
};

struct Mesh {
    std::vector<glm::vec2> positions;
    std::vector<float> values;
    std::vector<std::uint32_t> triangles;

    std::uint32_t add(glm::vec2 p, float v) {
        positions.push_back(p);
        values.push_back(v);
        return std::uint32_t(positions.size() - 1);
    }
    void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) { triangles.insert(triangles.end(), {a, b, c}); }
    MeshedSlab slab(double planeZ, double thickness, std::size_t order = 0) const {
        MeshedSlab s;
        s.order = order;
        s.planeZ = planeZ;
        s.zFar = planeZ - thickness / 2;
        s.zNear = planeZ + thickness / 2;
        s.thickness = thickness;
        s.positions = positions;
        s.values = values;
        s.triangles = triangles;
        return s;
    }
};

// Two triangles covering the pixel rectangle [x0, x1] x [y0, y1] with value v.
Mesh quad(const Scene& scene, double x0, double y0, double x1, double y1, float v, double planeZ = 0.0) {
    Mesh m;
    const auto a = m.add(scene.slabPoint(x0, y0, planeZ), v), b = m.add(scene.slabPoint(x1, y0, planeZ), v),
               c = m.add(scene.slabPoint(x1, y1, planeZ), v), d = m.add(scene.slabPoint(x0, y1, planeZ), v);
    m.triangle(a, b, c);
    m.triangle(a, c, d);
    return m;
}

std::shared_ptr<const TransferTable> constantTable(glm::dvec3 rgb, double opacity, double unitDistance = 1.0) {
    TransferFunction tf;
    tf.colors = {{0.0, rgb}, {1.0, rgb}};
    tf.opacities = {{0.0, opacity}, {1.0, opacity}};
    tf.unitDistance = unitDistance;
    return std::make_shared<TransferTable>(tf);
}

// Red from 0 to 1 over [rangeMin, rangeMax], green and blue 0.5; opacity from o0 to o1 per unitDistance.
std::shared_ptr<const TransferTable> linearTable(double o0, double o1, double unitDistance = 1.0,
                                                 double rangeMin = 0.0, double rangeMax = 1.0) {
    TransferFunction tf;
    tf.unitDistance = unitDistance;
    tf.rangeMin = rangeMin;
    tf.rangeMax = rangeMax;
    tf.colors = {{0.0, {0.0, 0.5, 0.5}}, {1.0, {1.0, 0.5, 0.5}}};
    tf.opacities = {{0.0, o0}, {1.0, o1}};
    return std::make_shared<TransferTable>(tf);
}

ImageRgba render(const Scene& scene, std::shared_ptr<const TransferTable> table, const std::vector<MeshedSlab>& slabs,
                 Classification classification = Classification::PerFragment, int threads = 0) {
    CompositorSettings settings;
    settings.width = scene.width;
    settings.height = scene.height;
    settings.classification = classification;
    settings.threads = threads;
    CpuCompositor compositor(settings);
    compositor.setTransferTable(std::move(table));
    compositor.beginFrame(scene.frame);
    for (const MeshedSlab& s : slabs) compositor.consumeSlab(s);
    compositor.endFrame(true);
    EXPECT_TRUE(compositor.frameComplete());
    return compositor.image();
}

double maxDifference(const ImageRgba& a, const ImageRgba& b) {
    double m = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c) m = std::max(m, double(std::abs(a.pixels()[i][c] - b.pixels()[i][c])));
    return m;
}

// A Delaunay mesh (the pipeline's mesher) of random points on a half-pixel lattice, bounded by a polygon
// beyond the screen: it covers every pixel, and lattice points put vertices and edges on pixel centres.
Mesh delaunayMesh(const Scene& scene, std::size_t n, std::uint32_t seed, double planeZ = 0.0, bool nanValues = false) {
    std::mt19937 rng(seed);
    std::vector<glm::vec2> points;
    std::vector<float> values;
    for (std::size_t i = 0; i < n; ++i) {
        const double sx = std::floor(unit(rng) * scene.width * 2) / 2, sy = std::floor(unit(rng) * scene.height * 2) / 2;
        points.push_back(scene.slabPoint(sx, sy, planeZ));
        values.push_back(float(unit(rng)));
    }
    std::vector<glm::vec2> polygon = {scene.slabPoint(-3.25, -3.25, planeZ), scene.slabPoint(scene.width + 3.25, -3.25, planeZ),
                                      scene.slabPoint(scene.width + 3.25, scene.height + 3.25, planeZ),
                                      scene.slabPoint(-3.25, scene.height + 3.25, planeZ)};
    const SlabMesh sm = triangulateSlab(points, values, polygon,
                                        nanValues ? BoundaryMode::Transparent : BoundaryMode::Nearest);
    return Mesh{sm.positions, sm.values, sm.triangles};
}

// ---- ImageRgba ----

TEST(ImageRgba, SizesAreValidated) {
    EXPECT_THROW(ImageRgba(0, 10), RangeError);
    EXPECT_THROW(ImageRgba(10, 0), RangeError);
    EXPECT_THROW(ImageRgba(-1, 10), RangeError);
    EXPECT_THROW(ImageRgba(65537, 1), RangeError);
    EXPECT_THROW(ImageRgba(65536, 65536), RangeError); // 2^32 pixels: refused before allocating
    EXPECT_THROW(ImageRgba(32768, 8193), RangeError);  // just over 2^28
    const ImageRgba one(1, 1);
    EXPECT_EQ(one.pixelCount(), 1u);
    EXPECT_EQ(ImageRgba(65536, 1).pixelCount(), 65536u);
    EXPECT_TRUE(ImageRgba().empty());
}

TEST(ImageRgba, FlattenOverBackground) {
    ImageRgba image(2, 1);
    image.at(0, 0) = {0.25f, 0.5f, 0.0f, 0.5f}; // premultiplied
    const ImageRgba flat = image.flattenOver({1.0, 0.0, 0.5});
    EXPECT_FLOAT_EQ(flat.at(0, 0).x, 0.75f);
    EXPECT_FLOAT_EQ(flat.at(0, 0).y, 0.5f);
    EXPECT_FLOAT_EQ(flat.at(0, 0).z, 0.25f);
    EXPECT_FLOAT_EQ(flat.at(0, 0).w, 1.0f);
    EXPECT_EQ(flat.at(1, 0), glm::vec4(1.0f, 0.0f, 0.5f, 1.0f)); // transparent: the background
}

// ---- CpuCompositor ----

TEST(CpuCompositor, SettingsAndCallsAreValidated) {
    CompositorSettings bad;
    bad.width = 0;
    EXPECT_THROW(CpuCompositor{bad}, RangeError);
    bad = {};
    bad.threads = -1;
    EXPECT_THROW(CpuCompositor{bad}, RangeError);
    bad = {};
    bad.background = {NAN, 0, 0};
    EXPECT_THROW(CpuCompositor{bad}, RangeError);

    Scene scene(8, 8, Projection::Orthographic);
    CpuCompositor compositor;
    EXPECT_THROW(compositor.beginFrame(scene.frame), RangeError); // no table
    const Mesh m = quad(scene, 0, 0, 8, 8, 0.5f);
    EXPECT_THROW(compositor.consumeSlab(m.slab(0, 1)), RangeError); // outside a frame
    compositor.setTransferTable(constantTable({1, 1, 1}, 0.5));
    compositor.beginFrame(scene.frame);
    Mesh broken = m;
    broken.triangles[4] = 4; // out of range
    EXPECT_THROW(compositor.consumeSlab(broken.slab(0, 1)), RangeError);
    Mesh mismatched = m;
    mismatched.values.pop_back();
    EXPECT_THROW(compositor.consumeSlab(mismatched.slab(0, 1)), RangeError);
    compositor.endFrame(false);
    EXPECT_FALSE(compositor.frameComplete());
    for (const glm::vec4& p : compositor.image().pixels()) EXPECT_EQ(p, glm::vec4(0.0f));
}

TEST(CpuCompositor, EmptyFrameIsTransparent) {
    Scene scene(40, 30, Projection::Perspective);
    CompositorSettings settings;
    settings.width = 40;
    settings.height = 30;
    settings.background = {0.1, 0.2, 0.3};
    CpuCompositor compositor(settings);
    compositor.setTransferTable(constantTable({1, 1, 1}, 1.0));
    compositor.beginFrame(scene.frame);
    compositor.endFrame(true);
    ASSERT_EQ(compositor.image().width(), 40);
    ASSERT_EQ(compositor.image().height(), 30);
    for (const glm::vec4& p : compositor.image().pixels()) EXPECT_EQ(p, glm::vec4(0.0f));
    const ImageRgba flat = compositor.flattened();
    for (const glm::vec4& p : flat.pixels()) EXPECT_EQ(p, glm::vec4(0.1f, 0.2f, 0.3f, 1.0f));
    EXPECT_EQ(compositor.slabCount(), 0u);
}

TEST(CpuCompositor, ConstantFullScreenSlabMatchesClosedForm) {
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        SCOPED_TRACE(projection == Projection::Orthographic ? "orthographic" : "perspective");
        Scene scene(24, 16, projection);
        const double opacity = 0.6, unitDistance = 0.5, thickness = 0.3;
        const glm::dvec3 rgb(0.9, 0.4, 0.2);
        const Mesh m = quad(scene, -1, -1, 25, 17, 0.5f);
        const ImageRgba image = render(scene, constantTable(rgb, opacity, unitDistance), {m.slab(0.0, thickness)});
        for (int row = 0; row < scene.height; ++row)
            for (int col = 0; col < scene.width; ++col) {
                const double alpha = 1.0 - std::exp(-opacity / unitDistance * thickness * scene.lengthFactor(col, row));
                const glm::vec4 p = image.at(col, row);
                ASSERT_NEAR(p.w, alpha, 1e-6) << col << "," << row;
                ASSERT_NEAR(p.x, rgb.x * alpha, 1e-6);
                ASSERT_NEAR(p.y, rgb.y * alpha, 1e-6);
                ASSERT_NEAR(p.z, rgb.z * alpha, 1e-6);
            }
    }
}

TEST(CpuCompositor, PerspectiveOffAxisPixelsGetMoreAlpha) {
    Scene scene(32, 32, Projection::Perspective, 90.0);
    const Mesh m = quad(scene, -1, -1, 33, 33, 0.5f);
    const ImageRgba image = render(scene, constantTable({1, 1, 1}, 0.2), {m.slab(0.0, 0.5)});
    const float centre = image.at(16, 16).w, edge = image.at(0, 16).w, corner = image.at(0, 0).w;
    EXPECT_GT(edge, centre * 1.2f);
    EXPECT_GT(corner, edge);
    // Orthographic: uniform.
    Scene ortho(32, 32, Projection::Orthographic);
    const Mesh mo = quad(ortho, -1, -1, 33, 33, 0.5f);
    const ImageRgba flat = render(ortho, constantTable({1, 1, 1}, 0.2), {mo.slab(0.0, 0.5)});
    EXPECT_EQ(flat.at(0, 0).w, flat.at(16, 16).w);
}

TEST(CpuCompositor, SlicingDoesNotChangeTheImage) {
    Scene scene(48, 40, Projection::Orthographic);
    const Mesh m = delaunayMesh(scene, 60, 5);
    const auto table = linearTable(0.15, 1.0, 0.5);
    const double length = 1.2;
    const ImageRgba one = render(scene, table, {m.slab(0.0, length)});
    for (int k : {2, 5, 16}) {
        SCOPED_TRACE(k);
        std::vector<MeshedSlab> slabs;
        for (int i = 0; i < k; ++i) slabs.push_back(m.slab(-length / 2 + (i + 0.5) * length / k, length / k, i));
        EXPECT_LE(maxDifference(render(scene, table, slabs), one), 1e-5);
    }
    // Per vertex, the interpolated alpha is not 1 - exp of an interpolated optical depth, so slicing is
    // invariant only where every vertex of a triangle has the same classification: a constant field.
    const Mesh constant = quad(scene, -1, -1, 49, 41, 0.7f);
    std::vector<MeshedSlab> thin;
    for (int i = 0; i < 7; ++i) thin.push_back(constant.slab(-length / 2 + (i + 0.5) * length / 7, length / 7, i));
    EXPECT_LE(maxDifference(render(scene, table, thin, Classification::PerVertex),
                            render(scene, table, {constant.slab(0.0, length)}, Classification::PerVertex)),
              1e-5);
    // Perspective, uniform field: each ray's length correction is the same in every slab.
    Scene persp(32, 32, Projection::Perspective);
    const auto uniform = constantTable({0.3, 0.6, 0.9}, 0.8);
    std::vector<MeshedSlab> slabs;
    std::vector<Mesh> meshes;
    for (int i = 0; i < 8; ++i) meshes.push_back(quad(persp, -40, -40, 72, 72, 0.5f, -0.5 + (i + 0.5) / 8));
    for (int i = 0; i < 8; ++i) slabs.push_back(meshes[std::size_t(i)].slab(-0.5 + (i + 0.5) / 8, 1.0 / 8, std::size_t(i)));
    const Mesh whole = quad(persp, -40, -40, 72, 72, 0.5f, 0.0);
    EXPECT_LE(maxDifference(render(persp, uniform, slabs), render(persp, uniform, {whole.slab(0.0, 1.0)})), 1e-5);
}

TEST(CpuCompositor, OverIsBackToFront) {
    Scene scene(8, 8, Projection::Orthographic);
    TransferFunction tf;
    tf.colors = {{0.0, {1, 0, 0}}, {1.0, {0, 1, 0}}}; // value 0 red, value 1 green
    tf.opacities = {{0.0, 0.5}, {1.0, 0.5}};
    const auto table = std::make_shared<TransferTable>(tf);
    const Mesh far = quad(scene, -1, -1, 9, 9, 0.0f), near = quad(scene, -1, -1, 9, 9, 1.0f);
    const ImageRgba image = render(scene, table, {far.slab(-0.5, 1.0, 0), near.slab(0.5, 1.0, 1)});
    const double a = 1.0 - std::exp(-0.5);
    const glm::vec4 p = image.at(3, 4);
    EXPECT_NEAR(p.y, a, 1e-6);                  // green in front
    EXPECT_NEAR(p.x, (1.0 - a) * a, 1e-6);      // red behind, attenuated
    EXPECT_NEAR(p.w, 1.0 - (1.0 - a) * (1.0 - a), 1e-6);
}

// Slabs are drawn in batches of about 128K triangles (one batch here holds two slabs, the third is drawn at
// endFrame): the picture is the closed form of "over" back to front, per pixel, for both classifications, and
// a slab's arrays need not outlive consumeSlab (the compositor keeps what it needs).
TEST(CpuCompositor, SlabsDrawnInSeveralBatchesKeepTheirOrder) {
    Scene scene(64, 64, Projection::Orthographic);
    TransferFunction tf;
    tf.colors = {{0.0, {1, 0, 0}}, {0.5, {0, 1, 0}}, {1.0, {0, 0, 1}}};
    tf.opacities = {{0.0, 0.5}, {1.0, 0.5}};
    const auto table = std::make_shared<TransferTable>(tf);
    // 230 x 230 cells of two triangles each: 105,800 triangles a slab, three slabs.
    const auto grid = [&](float value) {
        Mesh m;
        constexpr int n = 230;
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) m.add(scene.slabPoint(-1.0 + 66.0 * i / n, -1.0 + 66.0 * j / n), value);
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const std::uint32_t a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + n + 2, d = a + n + 1;
                m.triangle(a, c, b);
                m.triangle(a, d, c);
            }
        return m;
    };
    for (const Classification classification : {Classification::PerFragment, Classification::PerVertex}) {
        CompositorSettings settings;
        settings.width = settings.height = 64;
        settings.classification = classification;
        CpuCompositor compositor(settings);
        compositor.setTransferTable(table);
        compositor.beginFrame(scene.frame);
        const float values[3] = {0.0f, 0.5f, 1.0f}; // red far, green, blue near
        for (int k = 0; k < 3; ++k) {
            auto mesh = std::make_unique<Mesh>(grid(values[k]));
            compositor.consumeSlab(mesh->slab(-1.0 + k, 1.0, std::size_t(k)));
            mesh.reset(); // the slab's spans point into freed memory from here on
        }
        compositor.endFrame(true);
        EXPECT_GE(compositor.triangleCount(), 3u * 64u * 64u); // those that cover a pixel centre
        const double a = 1.0 - std::exp(-0.5); // (the table and the fast exponential are good to about 1e-4)
        for (const auto& [col, row] : {std::pair{0, 0}, std::pair{31, 17}, std::pair{63, 63}}) {
            const glm::vec4 p = compositor.image().at(col, row);
            EXPECT_NEAR(p.z, a, 1e-3);                         // blue in front
            EXPECT_NEAR(p.y, (1.0 - a) * a, 1e-3);             // green behind it
            EXPECT_NEAR(p.x, (1.0 - a) * (1.0 - a) * a, 1e-3); // red at the back
            EXPECT_NEAR(p.w, 1.0 - std::pow(1.0 - a, 3.0), 1e-3);
        }
    }
}

TEST(CpuCompositor, PerVertexAndPerFragmentAgreeOnLinearColourAndDifferOnOpacityRamp) {
    Scene scene(40, 40, Projection::Orthographic);
    // A linear field: value = sx / 40 at every vertex, so both interpolate the same linear function.
    Mesh m;
    std::mt19937 rng(9);
    for (int i = 0; i < 12; ++i) {
        const double sx = unit(rng) * 40, sy = unit(rng) * 40;
        m.add(scene.slabPoint(sx, sy), float(sx / 40));
    }
    const auto c0 = m.add(scene.slabPoint(-2, -2), -0.05f), c1 = m.add(scene.slabPoint(42, -2), 1.05f);
    const auto c2 = m.add(scene.slabPoint(42, 42), 1.05f), c3 = m.add(scene.slabPoint(-2, 42), -0.05f);
    // Not a Delaunay mesh: a fan from the corners through the points would overlap; use the mesher instead.
    std::vector<glm::vec2> polygon = {m.positions[c0], m.positions[c1], m.positions[c2], m.positions[c3]};
    std::vector<glm::vec2> pts(m.positions.begin(), m.positions.begin() + 12);
    std::vector<float> vals(m.values.begin(), m.values.begin() + 12);
    SlabMesh sm = triangulateSlab(pts, vals, polygon, BoundaryMode::Nearest);
    // Polygon vertices got the nearest point's value; make them the linear field's value too.
    for (std::size_t i = sm.dataVertexCount; i < sm.positions.size(); ++i)
        sm.values[i] = float((double(sm.positions[i].x) / scene.aspect() + 1.0) / 2.0);
    const Mesh linear{sm.positions, sm.values, sm.triangles};
    const auto colourOnly = linearTable(0.7, 0.7, 1.0, -0.1, 1.1);
    const double diffAgree = maxDifference(render(scene, colourOnly, {linear.slab(0, 1.0)}, Classification::PerFragment),
                                           render(scene, colourOnly, {linear.slab(0, 1.0)}, Classification::PerVertex));
    EXPECT_LE(diffAgree, 1e-5);
    const auto ramp = linearTable(0.0, 1.0, 1.0 / 3.0, -0.1, 1.1);
    const double diffRamp = maxDifference(render(scene, ramp, {linear.slab(0, 1.0)}, Classification::PerFragment),
                                          render(scene, ramp, {linear.slab(0, 1.0)}, Classification::PerVertex));
    EXPECT_GT(diffRamp, 1e-3); // alpha = 1 - exp(-o(v) L) is not linear in v
}

// Pixel centres strictly inside the triangle (a, b, c) in pixel coordinates; none may be on an edge.
std::vector<std::pair<int, int>> expectedPixels(const Scene& scene, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
    std::vector<std::pair<int, int>> out;
    const auto cross = [](glm::dvec2 p, glm::dvec2 q, glm::dvec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
    const double area = cross(a, b, c);
    for (int row = 0; row < scene.height; ++row)
        for (int col = 0; col < scene.width; ++col) {
            const glm::dvec2 p(col + 0.5, row + 0.5);
            const double e0 = cross(a, b, p) * area, e1 = cross(b, c, p) * area, e2 = cross(c, a, p) * area;
            EXPECT_TRUE(std::abs(e0) > 1e-6 && std::abs(e1) > 1e-6 && std::abs(e2) > 1e-6) << "centre on an edge";
            if (e0 > 0 && e1 > 0 && e2 > 0) out.emplace_back(col, row);
        }
    return out;
}

TEST(CpuCompositor, TriangleCoversExactlyTheExpectedPixels) {
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        SCOPED_TRACE(projection == Projection::Orthographic ? "orthographic" : "perspective");
        Scene scene(20, 14, projection, 60.0);
        const double planeZ = projection == Projection::Perspective ? -3.0 : 0.0;
        const glm::dvec2 a(2.3, 1.7), b(17.1, 4.2), c(5.6, 12.9);
        Mesh m;
        m.triangle(m.add(scene.slabPoint(a.x, a.y, planeZ), 0.5f), m.add(scene.slabPoint(b.x, b.y, planeZ), 0.5f),
                   m.add(scene.slabPoint(c.x, c.y, planeZ), 0.5f));
        const ImageRgba image = render(scene, constantTable({1, 1, 1}, 0.5), {m.slab(planeZ, 1.0)});
        const auto expected = expectedPixels(scene, a, b, c);
        ASSERT_GT(expected.size(), 40u);
        std::vector<std::pair<int, int>> covered;
        for (int row = 0; row < scene.height; ++row)
            for (int col = 0; col < scene.width; ++col)
                if (image.at(col, row).w > 0.0f) covered.emplace_back(col, row);
        EXPECT_EQ(covered, expected);
    }
}

TEST(CpuCompositor, FillRuleOnASquareWithCentresOnItsEdges) {
    // The square [2.5, 10.5]^2 has pixel centres on all four sides and on its diagonal: the top and left
    // sides are in, the bottom and right out, the diagonal counted once.
    Scene scene(13, 13, Projection::Orthographic);
    const Mesh m = quad(scene, 2.5, 2.5, 10.5, 10.5, 0.5f);
    const ImageRgba image = render(scene, constantTable({1, 1, 1}, 0.5), {m.slab(0, 1.0)});
    const float once = float(1.0 - std::exp(-0.5));
    for (int row = 0; row < 13; ++row)
        for (int col = 0; col < 13; ++col) {
            const bool inside = col >= 2 && col <= 9 && row >= 2 && row <= 9;
            EXPECT_NEAR(image.at(col, row).w, inside ? once : 0.0f, 1e-7) << col << "," << row;
        }
}

TEST(CpuCompositor, FanCoversItsUnionExactlyOnce) {
    // Spokes from a centre that is itself a pixel centre, along rows, columns and diagonals of centres.
    Scene scene(17, 17, Projection::Orthographic);
    Mesh m;
    const auto centre = m.add(scene.slabPoint(8.5, 8.5), 0.5f);
    const double r = 7.0;
    const int spokes = 16;
    std::vector<std::uint32_t> rim;
    for (int i = 0; i < spokes; ++i) {
        const double angle = 2.0 * M_PI * i / spokes;
        // Axis and diagonal spokes end on pixel centres (x.5); the others do not.
        double sx = 8.5 + r * std::cos(angle), sy = 8.5 + r * std::sin(angle);
        if (i % 2 == 0) sx = 8.5 + std::round(sx - 8.5), sy = 8.5 + std::round(sy - 8.5);
        rim.push_back(m.add(scene.slabPoint(sx, sy), 0.5f));
    }
    for (int i = 0; i < spokes; ++i) m.triangle(centre, rim[std::size_t(i)], rim[std::size_t((i + 1) % spokes)]);
    const float once = float(1.0 - std::exp(-0.5));
    for (Classification cls : {Classification::PerFragment, Classification::PerVertex}) {
        const ImageRgba image = render(scene, constantTable({1, 1, 1}, 0.5), {m.slab(0, 1.0)}, cls);
        int covered = 0;
        for (int row = 0; row < 17; ++row)
            for (int col = 0; col < 17; ++col) {
                const float a = image.at(col, row).w;
                if (a == 0.0f) continue;
                ++covered;
                EXPECT_NEAR(a, once, 1e-6) << "pixel " << col << "," << row << " covered more than once";
            }
        // Every centre within 4.5 pixels of the fan's centre is inside the union (the rim polygon's inner
        // radius is > 6), so all of them must be covered.
        for (int row = 0; row < 17; ++row)
            for (int col = 0; col < 17; ++col)
                if (std::hypot(col + 0.5 - 8.5, row + 0.5 - 8.5) < 4.5) {
                    EXPECT_GT(image.at(col, row).w, 0.0f) << col << "," << row;
                }
        EXPECT_GT(covered, 100);
    }
}

TEST(CpuCompositor, DelaunayMeshCoversEveryPixelExactlyOnce) {
    // Lattice points put vertices and edges on pixel centres; with perspective too.
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        Scene scene(70, 50, projection);
        const Mesh m = delaunayMesh(scene, 400, 17);
        const ImageRgba image = render(scene, constantTable({1, 1, 1}, 0.5), {m.slab(0, 1.0)});
        for (int row = 0; row < scene.height; ++row)
            for (int col = 0; col < scene.width; ++col) {
                const double once = 1.0 - std::exp(-0.5 * scene.lengthFactor(col, row));
                ASSERT_NEAR(image.at(col, row).w, once, 2e-6) << col << "," << row;
            }
    }
}

TEST(CpuCompositor, HugeTrianglesBeyondTheGuardBandAreClippedWatertight) {
    // A fan whose rim is millions of pixels away: the triangles are clipped before rasterizing, and the
    // shared spokes must still cover every pixel once.
    Scene scene(64, 48, Projection::Orthographic);
    Mesh m;
    const auto centre = m.add(scene.slabPoint(20.5, 20.5), 0.5f);
    std::vector<std::uint32_t> rim;
    for (int i = 0; i < 7; ++i) {
        const double angle = 2.0 * M_PI * (i + 0.3) / 7;
        rim.push_back(m.add(scene.slabPoint(20.5 + 3e6 * std::cos(angle), 20.5 + 3e6 * std::sin(angle)), 0.5f));
    }
    for (int i = 0; i < 7; ++i) m.triangle(centre, rim[std::size_t(i)], rim[std::size_t((i + 1) % 7)]);
    const ImageRgba image = render(scene, constantTable({1, 1, 1}, 0.5), {m.slab(0, 1.0)});
    const float once = float(1.0 - std::exp(-0.5));
    for (const glm::vec4& p : image.pixels()) ASSERT_NEAR(p.w, once, 1e-6);
}

TEST(CpuCompositor, NanVerticesFadeTheOpacity) {
    Scene scene(32, 32, Projection::Orthographic);
    // Value 0 at A, 1 at B, NaN at C; red = value, opacity constant.
    const glm::dvec2 a(1.25, 1.5), b(30.5, 3.75), c(10.25, 30.5);
    Mesh m;
    m.triangle(m.add(scene.slabPoint(a.x, a.y), 0.0f), m.add(scene.slabPoint(b.x, b.y), 1.0f),
               m.add(scene.slabPoint(c.x, c.y), NAN));
    const auto table = linearTable(0.8, 0.8);
    const double full = 1.0 - std::exp(-0.8);
    const auto cross = [](glm::dvec2 p, glm::dvec2 q, glm::dvec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
    const double area = cross(a, b, c);
    const ImageRgba fragment = render(scene, table, {m.slab(0, 1.0)}, Classification::PerFragment);
    const ImageRgba vertex = render(scene, table, {m.slab(0, 1.0)}, Classification::PerVertex);
    int checked = 0;
    for (int row = 0; row < 32; ++row)
        for (int col = 0; col < 32; ++col) {
            const glm::dvec2 p(col + 0.5, row + 0.5);
            const double ba = cross(b, c, p) / area, bb = cross(c, a, p) / area, bc = cross(a, b, p) / area;
            if (ba < 1e-3 || bb < 1e-3 || bc < 1e-3) continue; // away from the edges
            ++checked;
            const double value = bb / (ba + bb), alpha = full * (ba + bb);
            const glm::vec4 f = fragment.at(col, row);
            ASSERT_NEAR(f.w, alpha, 1e-5) << col << "," << row;
            ASSERT_NEAR(f.x, value * alpha, 1e-5);
            ASSERT_NEAR(f.y, 0.5 * alpha, 1e-5);
            // Per vertex: (0.5 a, 0.5 a, a) at A... interpolated premultiplied, C transparent black.
            const glm::vec4 v = vertex.at(col, row);
            ASSERT_NEAR(v.w, full * (ba + bb), 1e-5);
            ASSERT_NEAR(v.x, full * bb, 1e-5);
        }
    EXPECT_GT(checked, 100);
    // All three NaN: nothing.
    Mesh allNan = m;
    allNan.values = {NAN, NAN, NAN};
    for (Classification cls : {Classification::PerFragment, Classification::PerVertex}) {
        const ImageRgba nothing = render(scene, table, {allNan.slab(0, 1.0)}, cls);
        for (const glm::vec4& p : nothing.pixels()) ASSERT_EQ(p, glm::vec4(0.0f));
    }
}

TEST(CpuCompositor, TransparentBoundaryMeshFadesToTheBoundary) {
    Scene scene(40, 40, Projection::Orthographic);
    const Mesh m = delaunayMesh(scene, 200, 23, 0.0, true);
    const ImageRgba image = render(scene, constantTable({1, 1, 1}, 0.5), {m.slab(0, 1.0)});
    for (const glm::vec4& p : image.pixels()) {
        ASSERT_GE(p.w, 0.0f);
        ASSERT_LE(p.w, float(1.0 - std::exp(-0.5)) + 1e-6f);
        ASSERT_FALSE(std::isnan(p.w));
    }
}

TEST(CpuCompositor, SlabsBehindTheEyeOrWithoutThicknessDrawNothing) {
    Scene scene(16, 16, Projection::Perspective);
    const Mesh m = quad(scene, -1, -1, 17, 17, 0.5f);
    const auto table = constantTable({1, 1, 1}, 0.5);
    const ImageRgba behind = render(scene, table, {m.slab(10.0, 1.0), m.slab(12.0, 1.0)}); // view z = 0, +2
    for (const glm::vec4& p : behind.pixels()) ASSERT_EQ(p, glm::vec4(0.0f));
    const ImageRgba flat = render(scene, table, {m.slab(0.0, 0.0)});
    for (const glm::vec4& p : flat.pixels()) ASSERT_EQ(p, glm::vec4(0.0f));
}

// Issue 9 (the batched per-fragment path): several overlapping triangles in one slab composite in their
// order, over more fragments per tile than one batch holds, and every pixel matches a double-precision
// evaluation with std::expm1 and TransferTable::lookup, for a linear and a log-scale table. The corners lie on
// whole pixels, so snapping moves nothing and the reference's barycentrics are the compositor's.
TEST(CpuCompositor, OverlappingTrianglesOfOneSlabMatchAnExactPerPixelReference) {
    for (const bool logScale : {false, true}) {
        SCOPED_TRACE(logScale ? "log scale" : "linear");
        Scene scene(80, 72, Projection::Perspective, 60.0);
        TransferFunction tf;
        tf.rangeMin = 0.5;
        tf.rangeMax = 8.0;
        tf.scale = logScale ? ScalarScale::Log : ScalarScale::Linear;
        tf.unitDistance = 0.15;
        tf.colors = {{0.0, {0.1, 0.2, 0.9}}, {0.4, {0.9, 0.9, 0.2}}, {0.45, {1.0, 0.1, 0.1}}, {1.0, {0.2, 1.0, 0.3}}};
        tf.opacities = {{0.0, 0.0}, {0.3, 0.0}, {0.32, 0.5}, {0.7, 0.1}, {1.0, 1.0}};
        const auto table = std::make_shared<const TransferTable>(tf);
        // Corners in whole pixels, far enough out that the triangle covers the image.
        const double cx[3] = {-20.0, 3.0 * scene.width + 20.0, -20.0};
        const double cy[3] = {-20.0, -20.0, 3.0 * scene.height + 20.0};
        // Three layers with their own values (beyond the table's range at both ends), drawn 0, 1, 2, 0.
        const float layer[3][3] = {{-1.0f, 12.0f, 3.0f}, {9.0f, 0.7f, 2.0f}, {4.0f, 4.5f, -3.0f}};
        const int order[4] = {0, 1, 2, 0};
        Mesh m;
        std::uint32_t ids[3][3];
        for (int l = 0; l < 3; ++l)
            for (int k = 0; k < 3; ++k) ids[l][k] = m.add(scene.slabPoint(cx[k], cy[k]), layer[l][k]);
        for (int l : order) m.triangle(ids[l][0], ids[l][1], ids[l][2]);
        const double thickness = 0.4;
        const ImageRgba image = render(scene, table, {m.slab(0.0, thickness)});

        const double area = (cx[1] - cx[0]) * (cy[2] - cy[0]) - (cy[1] - cy[0]) * (cx[2] - cx[0]);
        double worst = 0.0;
        for (int row = 0; row < scene.height; ++row)
            for (int col = 0; col < scene.width; ++col) {
                const double px = col + 0.5 - cx[0], py = row + 0.5 - cy[0];
                const double b1 = (px * (cy[2] - cy[0]) - py * (cx[2] - cx[0])) / area;
                const double b2 = (py * (cx[1] - cx[0]) - px * (cy[1] - cy[0])) / area;
                const double b0 = 1.0 - b1 - b2;
                glm::dvec4 expected(0.0);
                for (int l : order) {
                    const double value = b0 * layer[l][0] + b1 * layer[l][1] + b2 * layer[l][2];
                    const glm::vec4 c = table->lookup(value);
                    const double alpha =
                        -std::expm1(-double(c.w) / tf.unitDistance * thickness * scene.lengthFactor(col, row));
                    expected = glm::dvec4(glm::dvec3(c) * alpha, alpha) + (1.0 - alpha) * expected;
                }
                const glm::vec4 got = image.at(col, row);
                for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(double(got[k]) - expected[k]));
            }
        EXPECT_LE(worst, 2e-6);
        // The first draw shows through the three over it: the comparison above sees every fragment.
        const Mesh withoutFirst{m.positions, m.values, {m.triangles.begin() + 3, m.triangles.end()}};
        EXPECT_GT(maxDifference(image, render(scene, table, {withoutFirst.slab(0.0, thickness)})), 0.01);
    }
}

TEST(CpuCompositor, ThreadCountDoesNotChangeABit) {
    // 200 x 150 pixels = 4 x 3 tiles, with partial tiles at the right and bottom.
    Scene scene(200, 150, Projection::Perspective);
    std::vector<Mesh> meshes;
    std::vector<MeshedSlab> slabs;
    for (int i = 0; i < 6; ++i) meshes.push_back(delaunayMesh(scene, 2000, 100u + unsigned(i), -1.0 + i * 0.4, i % 2 == 1));
    for (int i = 0; i < 6; ++i) slabs.push_back(meshes[std::size_t(i)].slab(-1.0 + i * 0.4, 0.4, std::size_t(i)));
    const auto table = linearTable(0.1, 1.0, 0.66);
    for (Classification cls : {Classification::PerFragment, Classification::PerVertex}) {
        const ImageRgba one = render(scene, table, slabs, cls, 1);
        const ImageRgba four = render(scene, table, slabs, cls, 4);
        ASSERT_EQ(one.pixelCount(), four.pixelCount());
        EXPECT_EQ(std::memcmp(one.pixels().data(), four.pixels().data(), one.pixelCount() * sizeof(glm::vec4)), 0);
        double sum = 0.0;
        for (const glm::vec4& p : one.pixels()) sum += p.w;
        EXPECT_GT(sum, 0.1 * double(one.pixelCount())); // it drew something
    }
}

TEST(CpuCompositor, FrameRestartsCleanAndFollowsNewSettings) {
    Scene scene(16, 16, Projection::Orthographic);
    const Mesh m = quad(scene, -1, -1, 17, 17, 0.5f);
    CompositorSettings settings;
    settings.width = 16;
    settings.height = 16;
    CpuCompositor compositor(settings);
    compositor.setTransferTable(constantTable({1, 1, 1}, 0.5));
    compositor.beginFrame(scene.frame);
    compositor.consumeSlab(m.slab(0, 1.0));
    compositor.endFrame(true);
    const float once = compositor.image().at(5, 5).w;
    compositor.beginFrame(scene.frame);
    compositor.consumeSlab(m.slab(0, 1.0));
    compositor.endFrame(true);
    EXPECT_EQ(compositor.image().at(5, 5).w, once); // cleared, not accumulated over frames
    EXPECT_EQ(compositor.slabCount(), 1u);
    settings.width = 8;
    compositor.setSettings(settings);
    Scene narrow(8, 16, Projection::Orthographic);
    compositor.beginFrame(narrow.frame);
    compositor.endFrame(true);
    EXPECT_EQ(compositor.image().width(), 8);
}

} // namespace
} // namespace slabcast

namespace slabcast {
namespace {

// Wireframes: a box from z = -1 to z = 1 seen down -z from z = 10 (orthographic): its front square's edges
// (view z = -9) lie in front of a slab at the centre plane (view z = -10), its back square's (view z = -11)
// behind it. The slab covers the back edges and leaves the front ones as they are.
TEST(CpuCompositor, WireframesHideWhatIsBehindThemAndAreCoveredByWhatIsInFront) {
    Scene scene(64, 64, Projection::Orthographic);
    scene.frame.bounds = Bounds{{-0.5, -0.5, -1.0}, {0.5, 0.5, 1.0}};
    const auto table = constantTable({0.2, 0.4, 0.9}, 0.5);
    CompositorSettings settings;
    settings.width = settings.height = 64;
    CpuCompositor compositor(settings);
    compositor.setTransferTable(table);
    compositor.setWireframes(true, false);
    compositor.beginFrame(scene.frame);
    compositor.endFrame(true);
    const ImageRgba lines = compositor.image();
    std::size_t linePixels = 0;
    for (const glm::vec4& p : lines.pixels())
        linePixels += p == glm::vec4(0.75f, 0.75f, 0.75f, 1.0f);
    // The front and back squares coincide in this view: the 4 sides of a 32-pixel square.
    EXPECT_GE(linePixels, 4u * 30u);
    EXPECT_LE(linePixels, 4u * 34u);

    const Mesh full = quad(scene, -1, -1, 65, 65, 0.5f);
    compositor.beginFrame(scene.frame);
    compositor.consumeSlab(full.slab(0.0, 0.5));
    compositor.endFrame(true);
    const ImageRgba covered = compositor.image();
    std::size_t unchanged = 0, inside = 0;
    for (std::size_t i = 0; i < lines.pixelCount(); ++i) {
        if (lines.pixels()[i].w != 1.0f) {
            inside += covered.pixels()[i].w > 0.0f; // the slab is drawn where there is no line
            continue;
        }
        unchanged += covered.pixels()[i] == lines.pixels()[i];
    }
    // The front edges hide the slab: those pixels stay line grey.
    EXPECT_EQ(unchanged, linePixels);
    EXPECT_EQ(inside, lines.pixelCount() - linePixels);

    // Move the slab in front of the front face: it now covers the lines.
    compositor.beginFrame(scene.frame);
    compositor.consumeSlab(full.slab(5.0, 0.5));
    compositor.endFrame(true);
    std::size_t stillGrey = 0;
    for (std::size_t i = 0; i < lines.pixelCount(); ++i)
        stillGrey += lines.pixels()[i].w == 1.0f && compositor.image().pixels()[i] == lines.pixels()[i];
    EXPECT_EQ(stillGrey, 0u);
    compositor.setWireframes(false, true); // no clip box in the frame: nothing
    compositor.beginFrame(scene.frame);
    compositor.endFrame(true);
    for (const glm::vec4& p : compositor.image().pixels())
        ASSERT_EQ(p.w, 0.0f);
}

} // namespace
} // namespace slabcast
