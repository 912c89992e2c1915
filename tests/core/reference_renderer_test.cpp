// SPDX-License-Identifier: BSD-3-Clause
#include "reference/reference_renderer.h"

#include "data/error.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "pipeline/frame_pipeline.h"
#include "reference/image_metrics.h"
#include "reference/tet_mesh.h"
#include "render/cpu_compositor.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace slabcast {
namespace {

// A volume of nx x ny x nz hexahedra over [lo, hi], values from `f`.
Volume hexGrid(glm::ivec3 n, glm::dvec3 lo, glm::dvec3 hi, double (*f)(const glm::dvec3&),
               CellType type = CellType::Hexahedron) {
    Volume v;
    std::vector<glm::dvec3> points;
    const auto index = [&](int i, int j, int k) { return std::uint32_t((k * (n.y + 1) + j) * (n.x + 1) + i); };
    for (int k = 0; k <= n.z; ++k)
        for (int j = 0; j <= n.y; ++j)
            for (int i = 0; i <= n.x; ++i)
                points.push_back(lo + (hi - lo) * glm::dvec3(double(i) / n.x, double(j) / n.y, double(k) / n.z));
    v.setPositions(points);
    std::vector<float> values;
    for (const auto& p : points) values.push_back(float(f(p)));
    v.addField("f", values);
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                if (type == CellType::Hexahedron) {
                    const std::uint32_t c[8] = {index(i, j, k),         index(i + 1, j, k),         index(i + 1, j + 1, k),
                                                index(i, j + 1, k),     index(i, j, k + 1),         index(i + 1, j, k + 1),
                                                index(i + 1, j + 1, k + 1), index(i, j + 1, k + 1)};
                    v.cells.add(CellType::Hexahedron, c);
                } else {
                    const std::uint32_t c[8] = {index(i, j, k),         index(i + 1, j, k),     index(i, j + 1, k),
                                                index(i + 1, j + 1, k), index(i, j, k + 1),     index(i + 1, j, k + 1),
                                                index(i, j + 1, k + 1), index(i + 1, j + 1, k + 1)};
                    v.cells.add(CellType::Voxel, c);
                }
            }
    v.finalize();
    return v;
}

double constantHalf(const glm::dvec3&) { return 0.5; }
double alongZ(const glm::dvec3& p) { return p.z; }

TransferFunction constantTf(glm::dvec3 rgb, double opacity, double unitDistance) {
    TransferFunction tf;
    tf.colors = {{0.0, rgb}, {1.0, rgb}};
    tf.opacities = {{0.0, opacity}, {1.0, opacity}};
    tf.unitDistance = unitDistance;
    return tf;
}

CompositorSettings sized(int w, int h, int threads = 2) {
    CompositorSettings s;
    s.width = w;
    s.height = h;
    s.threads = threads;
    return s;
}

// The pixel's ray as a segment between its near and far points, absolute coordinates (independent of the
// renderer: from the inverse of projection * view).
struct Ray {
    glm::dvec3 a, b;
};
Ray pixelRay(const Camera& camera, const CompositorSettings& s, int col, int row) {
    const glm::dmat4 pv = s.regionMatrix() * camera.projectionMatrix(double(s.fullWidth()) / s.fullHeight(), 0.1, 100.0) *
                          camera.viewMatrix();
    const glm::dmat4 inv = glm::inverse(pv);
    const double nx = 2.0 * (col + 0.5) / s.width - 1.0, ny = 1.0 - 2.0 * (row + 0.5) / s.height;
    const glm::dvec4 n = inv * glm::dvec4(nx, ny, -1.0, 1.0), f = inv * glm::dvec4(nx, ny, 1.0, 1.0);
    return {glm::dvec3(n) / n.w, glm::dvec3(f) / f.w};
}

// Length of the part of the (infinite) line through the ray inside the box; `margin` the smallest distance of
// the entry or exit from a box edge crossing (to skip ambiguous pixels).
double chord(const Ray& ray, const Bounds& box, double* margin = nullptr) {
    const glm::dvec3 d = ray.b - ray.a;
    double t0 = -1e30, t1 = 1e30;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
            if (ray.a[k] < box.min[k] || ray.a[k] > box.max[k]) return 0.0;
            if (margin) *margin = std::min(*margin, std::min(ray.a[k] - box.min[k], box.max[k] - ray.a[k]));
            continue;
        }
        double ta = (box.min[k] - ray.a[k]) / d[k], tb = (box.max[k] - ray.a[k]) / d[k];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (t1 <= t0) return 0.0;
    if (margin) {
        // Distance of the entry and exit points from the box's other faces.
        for (double t : {t0, t1}) {
            const glm::dvec3 p = ray.a + t * d;
            int onFace = 0;
            for (int k = 0; k < 3; ++k) {
                const double m = std::min(p[k] - box.min[k], box.max[k] - p[k]);
                if (m < 1e-9) ++onFace;
                else *margin = std::min(*margin, m);
            }
            if (onFace > 1) *margin = 0.0;
        }
    }
    return (t1 - t0) * glm::length(d);
}

// Riemann sum (midpoints) of the emission-absorption integral with colorAt/opacityAt, front to back, value
// linear from v0 to v1 over `length`.
glm::dvec4 riemann(const TransferFunction& tf, double v0, double v1, double length, int steps = 1000000) {
    const double dx = length / steps;
    glm::dvec3 c(0.0);
    double tau = 0.0;
    for (int i = 0; i < steps; ++i) {
        const double v = v0 + (v1 - v0) * (i + 0.5) / steps;
        const double t = tf.normalize(v);
        const double sigma = tf.opacityAt(t) / tf.unitDistance;
        // exact within the step for constant sigma
        c += std::exp(-tau) * -std::expm1(-sigma * dx) * tf.colorAt(t);
        tau += sigma * dx;
    }
    return glm::dvec4(c, -std::expm1(-tau));
}

// As riemann(), with steps uniform in log(value) (v0, v1 > 0) and Richardson-extrapolated from `steps` and
// 2 * steps: accurate to ~1e-12 for a log-scale transfer function, whose pieces are smooth in log(value).
glm::dvec4 riemannLogSteps(const TransferFunction& tf, double v0, double v1, double length, int steps) {
    const double l0 = std::log(v0), l1 = std::log(v1);
    const auto xAt = [&](double s) { return (std::exp(l0 + (l1 - l0) * s) - v0) / (v1 - v0) * length; };
    glm::dvec3 c(0.0);
    double tau = 0.0, xa = 0.0;
    for (int i = 0; i < steps; ++i) {
        const double xb = i + 1 == steps ? length : xAt(double(i + 1) / steps);
        const double v = v0 + (v1 - v0) * (0.5 * (xa + xb) / length);
        const double t = tf.normalize(v);
        const double sigma = tf.opacityAt(t) / tf.unitDistance;
        c += std::exp(-tau) * -std::expm1(-sigma * (xb - xa)) * tf.colorAt(t);
        tau += sigma * (xb - xa);
        xa = xb;
    }
    return glm::dvec4(c, -std::expm1(-tau));
}
glm::dvec4 riemannLog(const TransferFunction& tf, double v0, double v1, double length, int steps = 200000) {
    return (4.0 * riemannLogSteps(tf, v0, v1, length, 2 * steps) - riemannLogSteps(tf, v0, v1, length, steps)) / 3.0;
}

double maxAbs(const glm::dvec4& a, const glm::dvec4& b) {
    double m = 0.0;
    for (int k = 0; k < 4; ++k) m = std::max(m, std::abs(a[k] - b[k]));
    return m;
}

bool bitwiseEqual(const ImageRgba& a, const ImageRgba& b) {
    return a.width() == b.width() && a.height() == b.height() &&
           std::memcmp(a.pixels().data(), b.pixels().data(), a.pixelCount() * sizeof(glm::vec4)) == 0;
}

// ---- TetMesh ----

TEST(TetMesh, SplitsEveryCellTypeIntoTetsThatFillIt) {
    Volume v;
    const std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    v.setPositions(p);
    v.addField("f", std::vector<float>(8, 1.0f));
    const std::uint32_t hex[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    const std::uint32_t voxel[8] = {0, 1, 3, 2, 4, 5, 7, 6};
    const std::uint32_t wedge[6] = {0, 1, 3, 4, 5, 7};    // half the cube: prism over triangle 0 1 3
    const std::uint32_t pyramid[5] = {0, 1, 2, 3, 6};     // base z = 0, apex (1,1,1): volume 1/3
    const std::uint32_t tetra[4] = {0, 1, 3, 4};          // volume 1/6
    const struct {
        CellType type;
        std::span<const std::uint32_t> c;
        std::size_t tets;
        double volume;
    } cases[] = {{CellType::Hexahedron, hex, 6, 1.0}, {CellType::Voxel, voxel, 6, 1.0}, {CellType::Wedge, wedge, 3, 0.5},
                 {CellType::Pyramid, pyramid, 2, 1.0 / 3.0}, {CellType::Tetra, tetra, 1, 1.0 / 6.0}};
    for (const auto& c : cases) {
        Volume one = v;
        one.cells.add(c.type, c.c);
        one.finalize();
        const TetMesh mesh = TetMesh::fromVolume(one, 0);
        ASSERT_EQ(mesh.tets.size(), c.tets) << cellTypeName(c.type);
        EXPECT_EQ(mesh.sourceCells, 1u);
        EXPECT_FALSE(mesh.fromDelaunay);
        double sum = 0.0;
        for (const auto& t : mesh.tets) {
            const double vol = std::abs(orientedVolume6(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]],
                                                        mesh.positions[t[3]])) / 6.0;
            EXPECT_GT(vol, 1e-3) << cellTypeName(c.type);
            sum += vol;
        }
        EXPECT_NEAR(sum, c.volume, 1e-12) << cellTypeName(c.type); // no overlap, no gap
    }
    EXPECT_THROW(TetMesh::fromVolume(v, 1), RangeError);
}

TEST(TetMesh, DropsFlatAndNonFiniteTetsAndCountsThem) {
    Volume v;
    v.setPositions(std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 1, 1}});
    v.addField("f", {1.0f, 2.0f, 3.0f, 4.0f, std::numeric_limits<float>::quiet_NaN(), 5.0f});
    const std::uint32_t flat[4] = {0, 1, 2, 3}, nan[4] = {0, 1, 2, 4}, good[4] = {0, 1, 2, 5};
    v.cells.add(CellType::Tetra, flat);
    v.cells.add(CellType::Tetra, nan);
    v.cells.add(CellType::Tetra, good);
    v.finalize();
    const TetMesh mesh = TetMesh::fromVolume(v, 0);
    EXPECT_EQ(mesh.tets.size(), 1u);
    EXPECT_EQ(mesh.flatTets, 1u);
    EXPECT_EQ(mesh.nonFiniteTets, 1u);
}

// ---- Segment integration against Riemann sums ----

TEST(ReferenceRenderer, SegmentIntegralMatchesRiemannSums) {
    TransferFunction ramp = TransferFunction::ramp(0.0, 1.0, 0.8);
    ramp.unitDistance = 0.25;
    TransferFunction step; // colour and opacity steps at t = 0.5
    step.colors = {{0.0, {1, 0, 0}}, {0.5, {1, 0, 0}}, {0.5, {0, 0, 1}}, {1.0, {0, 1, 1}}};
    step.opacities = {{0.0, 0.1}, {0.5, 0.1}, {0.5, 0.9}, {1.0, 0.3}};
    step.unitDistance = 0.5;
    TransferFunction log = TransferFunction::ramp(1e-3, 1e2, 1.0);
    log.scale = ScalarScale::Log;
    log.opacities = {{0.0, 0.0}, {0.3, 1.0}, {0.6, 0.2}, {1.0, 0.7}};
    log.colors = {{0.0, {0, 0, 0}}, {0.5, {1, 0.5, 0}}, {1.0, {1, 1, 1}}};
    TransferFunction zero = constantTf({1, 1, 1}, 0.0, 1.0);
    const struct {
        const char* name;
        const TransferFunction& tf;
        double v0, v1, length;
    } cases[] = {{"ramp up", ramp, 0.0, 1.0, 1.0},          {"ramp down", ramp, 1.0, 0.0, 1.0},
                 {"ramp beyond range", ramp, -0.5, 1.7, 0.8}, {"ramp thick (tau ~ 30)", ramp, 0.2, 0.9, 12.0},
                 {"step", step, 0.0, 1.0, 1.3},              {"step reversed", step, 1.0, 0.2, 2.0},
                 {"constant value on the step", step, 0.5, 0.5, 1.0}, {"log", log, 1e-4, 80.0, 1.5},
                 {"log reversed", log, 50.0, 0.02, 0.7},     {"transparent", zero, 0.0, 1.0, 5.0}};
    for (const auto& c : cases) {
        const glm::dvec4 exact = ReferenceRenderer::integrateSegment(c.tf, c.v0, c.v1, c.length);
        const glm::dvec4 brute = riemann(c.tf, c.v0, c.v1, c.length);
        // The Riemann sum's own error is O(h^2) away from steps, O(h) at a step: below 1e-6 here.
        EXPECT_LT(maxAbs(exact, brute), 2e-6) << c.name << " alpha " << exact.w << " vs " << brute.w;
    }
    // Closed forms: constant sigma gives 1 - exp(-sigma L); a linear sigma from 0 to s over L gives
    // 1 - exp(-s L / 2).
    const glm::dvec4 constant = ReferenceRenderer::integrateSegment(constantTf({0.2, 0.4, 0.6}, 0.7, 0.5), 0.1, 0.9, 1.7);
    EXPECT_NEAR(constant.w, -std::expm1(-1.4 * 1.7), 1e-15);
    EXPECT_NEAR(constant.x, 0.2 * constant.w, 1e-14);
    TransferFunction linear = constantTf({1, 1, 1}, 0.0, 2.0);
    linear.opacities = {{0.0, 0.0}, {1.0, 1.0}};
    EXPECT_NEAR(ReferenceRenderer::integrateSegment(linear, 0.0, 1.0, 3.0).w, -std::expm1(-0.5 * 3.0 / 2.0), 1e-15);
    EXPECT_NEAR(ReferenceRenderer::integrateSegment(linear, 0.0, 1.0, 3.0).x, -std::expm1(-0.5 * 3.0 / 2.0), 1e-13);
    // Huge optical depth stays finite and opaque.
    const glm::dvec4 opaque = ReferenceRenderer::integrateSegment(constantTf({1, 1, 1}, 1.0, 1e-9), 0.0, 1.0, 1e3);
    EXPECT_EQ(opaque.w, 1.0);
    EXPECT_NEAR(opaque.x, 1.0, 1e-12);
}

// ---- Closed forms on meshes ----

void expectConstantBox(const Camera& camera, const CompositorSettings& settings, glm::ivec3 cells, const char* name,
                       double* worst = nullptr) {
    const glm::dvec3 lo(-1.0, -0.5, -0.75), hi(1.0, 0.5, 0.75);
    const TetMesh mesh = TetMesh::fromVolume(hexGrid(cells, lo, hi, constantHalf), 0);
    const double sigma = 0.7 / 0.5;
    const ImageRgba image = ReferenceRenderer::render(mesh, camera, constantTf({0.2, 0.6, 1.0}, 0.7, 0.5), settings);
    Bounds box;
    box.extend(lo);
    box.extend(hi);
    int inside = 0;
    double err = 0.0;
    for (int row = 0; row < settings.height; ++row)
        for (int col = 0; col < settings.width; ++col) {
            double margin = 1e30;
            const double length = chord(pixelRay(camera, settings, col, row), box, &margin);
            if (margin < 1e-7) continue; // the ray grazes an edge of the box: either side is right
            const double alpha = -std::expm1(-sigma * length);
            const glm::vec4 p = image.at(col, row);
            err = std::max({err, std::abs(p.w - alpha), std::abs(p.x - 0.2 * alpha), std::abs(p.z - 1.0 * alpha)});
            if (length > 0) ++inside;
        }
    EXPECT_GT(inside, settings.width * settings.height / 10) << name;
    EXPECT_LT(err, 2e-6) << name;
    if (worst) *worst = std::max(*worst, err);
}

TEST(ReferenceRenderer, ConstantBoxOrthographicAlongAnAxisIsOneMinusExpSigmaL) {
    const Bounds box = hexGrid({1, 1, 1}, {-1, -0.5, -0.75}, {1, 0.5, 0.75}, constantHalf).bounds();
    double worst = 0.0;
    for (ViewAxis axis : {ViewAxis::PlusX, ViewAxis::MinusY, ViewAxis::PlusZ})
        for (glm::ivec3 cells : {glm::ivec3(1, 1, 1), glm::ivec3(3, 2, 5)})
            expectConstantBox(Camera::axisView(box, axis, Projection::Orthographic), sized(61, 47), cells, "axis", &worst);
    std::printf("constant box, orthographic axis views: max |error| %.3g\n", worst);
}

TEST(ReferenceRenderer, ConstantBoxPerspectiveAtAnAngleIsOneMinusExpSigmaL) {
    Camera camera;
    camera.eye = {3.1, 2.2, -4.3};
    camera.centre = {0.1, -0.05, 0.02};
    camera.up = {0, 0, 1};
    camera.viewAngle = 25.0;
    double worst = 0.0;
    for (glm::ivec3 cells : {glm::ivec3(1, 1, 1), glm::ivec3(4, 3, 2)}) {
        expectConstantBox(camera, sized(64, 48), cells, "perspective", &worst);
        camera.projection = Projection::Orthographic;
        camera.parallelScale = 1.2;
        expectConstantBox(camera, sized(50, 50, 3), cells, "orthographic oblique", &worst);
        camera.projection = Projection::Perspective;
    }
    std::printf("constant box, oblique views: max |error| %.3g\n", worst);
}

// A session's clip box: the data inside it. A constant box clipped is the smaller box's 1 - exp(-sigma L); a
// linear field clipped equals the mesh of the clipped region (the values where rays cross the box are the
// field's, the scalar being linear along each interval).
TEST(ReferenceRenderer, ClipBoxKeepsTheDataInsideIt) {
    const glm::dvec3 lo(-1.0, -0.5, -0.75), hi(1.0, 0.5, 0.75);
    const Bounds clip{{-0.3, -1.0, -0.2}, {0.6, 0.25, 2.0}};
    const Bounds inside{{-0.3, -0.5, -0.2}, {0.6, 0.25, 0.75}}; // the box and the clip box intersected
    Camera camera;
    camera.eye = {3.1, 2.2, -4.3};
    camera.centre = {0.1, -0.05, 0.02};
    camera.up = {0, 0, 1};
    camera.viewAngle = 25.0;
    const CompositorSettings settings = sized(64, 48);
    const TetMesh constant = TetMesh::fromVolume(hexGrid({3, 2, 2}, lo, hi, constantHalf), 0);
    const double sigma = 0.7 / 0.5;
    const ImageRgba image =
        ReferenceRenderer::render(constant, camera, constantTf({0.2, 0.6, 1.0}, 0.7, 0.5), settings, nullptr, nullptr, &clip);
    double err = 0.0;
    int lit = 0;
    for (int row = 0; row < settings.height; ++row)
        for (int col = 0; col < settings.width; ++col) {
            double margin = 1e30;
            const double length = chord(pixelRay(camera, settings, col, row), inside, &margin);
            if (margin < 1e-7) continue;
            err = std::max(err, std::abs(image.at(col, row).w + std::expm1(-sigma * length)));
            lit += length > 0;
        }
    EXPECT_GT(lit, 100);
    EXPECT_LT(err, 2e-6);

    const auto linear = [](const glm::dvec3& p) { return 0.5 + 0.2 * p.x - 0.3 * p.y + 0.25 * p.z; };
    TransferFunction tf = constantTf({0.3, 0.5, 0.9}, 0.8, 0.6);
    tf.rangeMin = 0.0;
    tf.rangeMax = 1.0;
    tf.opacities = {{0.0, 0.1}, {1.0, 0.9}};
    tf.colors = {{0.0, {0.1, 0.2, 0.9}}, {1.0, {0.9, 0.3, 0.1}}};
    const ImageRgba clipped = ReferenceRenderer::render(TetMesh::fromVolume(hexGrid({4, 3, 3}, lo, hi, linear), 0),
                                                        camera, tf, settings, nullptr, nullptr, &clip);
    const ImageRgba smaller =
        ReferenceRenderer::render(TetMesh::fromVolume(hexGrid({2, 2, 2}, inside.min, inside.max, linear), 0), camera,
                                  tf, settings);
    double diff = 0.0;
    for (int row = 0; row < settings.height; ++row)
        for (int col = 0; col < settings.width; ++col) {
            const glm::vec4 a = clipped.at(col, row), b = smaller.at(col, row);
            diff = std::max({diff, double(std::abs(a.x - b.x)), double(std::abs(a.w - b.w))});
        }
    EXPECT_LT(diff, 1e-5);
}

TEST(ReferenceRenderer, LinearFieldAlongTheViewAxisMatchesARiemannSum) {
    // value = z over [0, 2]; the ray runs from z = 2 to z = 0 (eye on +z).
    const TetMesh mesh = TetMesh::fromVolume(hexGrid({2, 2, 3}, {-1, -1, 0}, {1, 1, 2}, alongZ), 0);
    TransferFunction tf = TransferFunction::ramp(0.0, 2.0, 0.9);
    tf.colors = {{0.0, {0, 0, 1}}, {0.4, {0, 1, 0}}, {1.0, {1, 0, 0}}};
    tf.unitDistance = 0.6;
    Camera camera;
    camera.eye = {0, 0, 5};
    camera.centre = {0, 0, 1};
    camera.projection = Projection::Orthographic;
    camera.parallelScale = 2.0;
    const CompositorSettings s = sized(32, 32);
    const ImageRgba image = ReferenceRenderer::render(mesh, camera, tf, s);
    const glm::dvec4 expected = riemann(tf, 2.0, 0.0, 2.0);
    double err = 0.0;
    for (int row = 9; row < 23; ++row)
        for (int col = 9; col < 23; ++col) err = std::max(err, maxAbs(glm::dvec4(image.at(col, row)), expected));
    EXPECT_LT(err, 1e-6);
    EXPECT_GT(expected.w, 0.3);
    std::printf("linear field along the axis: max |error| against 1e6-step Riemann %.3g\n", err);
}

// Issue 17: a log scale took 15 to 100 times as long as a linear one, because every piece was halved until
// t was linear in distance to 1e-7. The closed-form optical depth and the quadrature over log-geometric
// sub-pieces must give what that algorithm gave, to its own tolerance, and agree with a fine log-step sum to
// 1e-11 (the old one was off by up to 6e-8).
TEST(ReferenceRenderer, Issue17LogScaleMatchesTheFormerHalvingAndAFineLogStepSum) {
    TransferFunction log = TransferFunction::ramp(1e-3, 1e2, 1.0);
    log.scale = ScalarScale::Log;
    log.opacities = {{0.0, 0.0}, {0.3, 1.0}, {0.6, 0.2}, {1.0, 0.7}};
    log.colors = {{0.0, {0, 0, 0}}, {0.5, {1, 0.5, 0}}, {1.0, {1, 1, 1}}};
    // The default ramp over the halos scene's temperature (4 decades), as slabcast-cli makes it.
    TransferFunction wide = TransferFunction::ramp(1386.947509765625, 19678084.0, 1.0);
    wide.scale = ScalarScale::Log;
    wide.colors = {{0.0, {0.230, 0.299, 0.754}}, {0.5, {0.865, 0.865, 0.865}}, {1.0, {0.706, 0.016, 0.150}}};
    wide.opacities = {{0.0, 0.0}, {1.0, 1.0}};
    wide.unitDistance = 0.17298130774427226;
    // `before`: integrateSegment() of the halving algorithm (commit a11a167), printed with %.17g.
    const struct {
        const char* name;
        const TransferFunction& tf;
        double v0, v1, length;
        glm::dvec4 before;
    } cases[] = {
        {"below the range to near the top", log, 1e-4, 80.0, 1.5,
         {0.57477982980854336, 0.51250578033178107, 0.45023173085501905, 0.57551323109425068}},
        {"reversed", log, 50.0, 0.02, 0.7, {0.30606932948776322, 0.2674325760450541, 0.2287958226023433, 0.30638260045971094}},
        {"narrow", log, 0.5, 0.52, 0.3, {0.1012885463632965, 0.054844797238918962, 0.0084010481145414123, 0.10128854636329648}},
        {"thick (tau ~ 7.5)", log, 0.01, 10.0, 20.0,
         {0.93425626395047767, 0.5558182966348012, 0.17738032931912262, 0.99943342108495781}},
        {"nearly constant", log, 3.0, 3.0000001, 1.0,
         {0.27332817661395409, 0.19007904285829302, 0.1068299091026319, 0.27332817661395403}},
        {"one decade", log, 0.2, 2.0, 2.0, {0.43179154831631616, 0.24914353682449941, 0.066495525332683547, 0.43427570333681259}},
        {"temperature, 2.7 decades", wide, 2000.0, 1e6, 0.05,
         {0.12735012296210646, 0.10432750439258981, 0.11018153885222001, 0.1555805213269752}},
        {"temperature, narrow", wide, 1e4, 1.2e4, 0.01,
         {0.0062807238703287442, 0.0067671025724654749, 0.009974382419888848, 0.012435627425810631}},
        {"temperature, falling", wide, 1.5e7, 1500.0, 0.3,
         {0.57106386868088399, 0.13063639321641843, 0.21629239628802466, 0.77771744471926152}}};
    double worstBefore = 0.0, worstFine = 0.0;
    for (const auto& c : cases) {
        const glm::dvec4 now = ReferenceRenderer::integrateSegment(c.tf, c.v0, c.v1, c.length);
        const double before = maxAbs(now, c.before), fine = maxAbs(now, riemannLog(c.tf, c.v0, c.v1, c.length));
        EXPECT_LT(before, 1e-7) << c.name;
        EXPECT_LT(fine, 1e-11) << c.name;
        worstBefore = std::max(worstBefore, before);
        worstFine = std::max(worstFine, fine);
    }
    std::printf("log scale: max |change| against the halving algorithm %.3g, against a fine log-step sum %.3g\n",
                worstBefore, worstFine);
}

TEST(ReferenceRenderer, LogScaleFieldAlongTheViewAxisMatchesAFineLogStepSum) {
    // value = z over [0.01, 2]: every pixel's intervals together run from 2 down to 0.01.
    const TetMesh mesh = TetMesh::fromVolume(hexGrid({2, 2, 5}, {-1, -1, 0.01}, {1, 1, 2}, alongZ), 0);
    TransferFunction tf = TransferFunction::ramp(0.02, 2.0, 0.9);
    tf.scale = ScalarScale::Log;
    tf.colors = {{0.0, {0, 0, 1}}, {0.4, {0, 1, 0}}, {1.0, {1, 0, 0}}};
    tf.opacities = {{0.0, 0.1}, {0.5, 0.9}, {1.0, 0.3}};
    tf.unitDistance = 0.6;
    Camera camera;
    camera.eye = {0, 0, 5};
    camera.centre = {0, 0, 1};
    camera.projection = Projection::Orthographic;
    camera.parallelScale = 2.0;
    const ImageRgba image = ReferenceRenderer::render(mesh, camera, tf, sized(32, 32));
    const glm::dvec4 expected = riemannLog(tf, 2.0, 0.01, 1.99);
    double err = 0.0;
    for (int row = 9; row < 23; ++row)
        for (int col = 9; col < 23; ++col) err = std::max(err, maxAbs(glm::dvec4(image.at(col, row)), expected));
    EXPECT_LT(err, 1e-6); // the image is float
    EXPECT_GT(expected.w, 0.3);
}

TEST(ReferenceRenderer, StepTransferFunctionCountsOnlyTheOpaquePart) {
    // value = z over [0, 2], opacity 0 below t = 0.25 (z = 0.5) and 1 / unitDistance above: alpha from the
    // 1.5 units above z = 0.5.
    const TetMesh mesh = TetMesh::fromVolume(hexGrid({2, 2, 3}, {-1, -1, 0}, {1, 1, 2}, alongZ), 0);
    TransferFunction tf = constantTf({1, 1, 1}, 0.0, 0.8);
    tf.rangeMax = 2.0;
    tf.opacities = {{0.0, 0.0}, {0.25, 0.0}, {0.25, 0.6}, {1.0, 0.6}};
    const Camera camera = Camera::axisView(mesh.bounds(), ViewAxis::MinusZ, Projection::Orthographic);
    const ImageRgba image = ReferenceRenderer::render(mesh, camera, tf, sized(16, 16));
    const double alpha = -std::expm1(-0.6 / 0.8 * 1.5);
    EXPECT_NEAR(image.at(8, 8).w, alpha, 1e-6);
    EXPECT_NEAR(image.at(8, 8).x, alpha, 1e-6);
}

TEST(ReferenceRenderer, RaysThroughSharedEdgesAndVerticesNeitherCrackNorDouble) {
    // 4 x 4 x 4 unit cubes over [0, 4]^3, pixels of 0.5 units centred on every grid line: many rays run
    // exactly along shared faces, edges and vertices of the tets.
    for (CellType type : {CellType::Hexahedron, CellType::Voxel}) {
        const TetMesh mesh = TetMesh::fromVolume(hexGrid({4, 4, 4}, {0, 0, 0}, {4, 4, 4}, constantHalf, type), 0);
        Camera camera;
        camera.projection = Projection::Orthographic;
        camera.centre = {1.75, 1.75, 2.0};
        camera.eye = {1.75, 1.75, 10.0};
        camera.parallelScale = 2.5; // 10 pixels of 0.5: centres at -0.5, 0, 0.5, ..., 4
        const ImageRgba image = ReferenceRenderer::render(mesh, camera, constantTf({1, 1, 1}, 0.5, 1.0), sized(10, 10));
        const float full = float(-std::expm1(-0.5 * 4.0));
        int fullCount = 0;
        for (int row = 0; row < 10; ++row)
            for (int col = 0; col < 10; ++col) {
                const double x = -0.5 + 0.5 * col, y = 4.0 - 0.5 * row; // row 0 at the top
                const float a = image.at(col, row).w;
                if (x > 0 && x < 4 && y > 0 && y < 4) {
                    EXPECT_NEAR(a, full, 1e-6) << "interior pixel " << col << "," << row;
                    ++fullCount;
                } else if (x < 0 || x > 4 || y < 0 || y > 4) {
                    EXPECT_EQ(a, 0.0f) << "outside " << col << "," << row;
                } else {
                    EXPECT_TRUE(std::abs(a - full) < 1e-6 || a == 0.0f) << "boundary " << col << "," << row << ": " << a;
                }
            }
        EXPECT_EQ(fullCount, 7 * 7);
    }
}

// ---- Every cell kind against closed forms (issue 17) ----

// One cell of each kind the readers keep, corners in VTK order, with its faces (for the analytic chord) and
// volume, on reference corners in [0, 1]^3.
struct CellCase {
    CellType type;
    std::vector<glm::dvec3> corners;
    std::vector<std::vector<int>> faces; ///< a polyhedron's faces are its cell's (the others' only the test's)
    double volume;
    std::size_t tets = 0;                ///< how many tets the split gives
    std::string label = std::string(cellTypeName(type));
};

// Two rings of n corners (a regular n-gon of radius 0.5 about (0.5, 0.5), at z = 0 and z = 1), VTK's prism
// order, with its faces.
CellCase prismCase(CellType type, int n) {
    CellCase c{type, {}, {}, 0.5 * n * 0.25 * std::sin(2.0 * std::numbers::pi / n), std::size_t(3 * (n - 2))};
    for (int z = 0; z < 2; ++z)
        for (int k = 0; k < n; ++k)
            c.corners.push_back({0.5 + 0.5 * std::cos(2.0 * std::numbers::pi * k / n), 0.5 + 0.5 * std::sin(2.0 * std::numbers::pi * k / n), double(z)});
    std::vector<int> bottom, top;
    for (int k = 0; k < n; ++k) bottom.push_back(k), top.push_back(n + k);
    c.faces = {bottom, top};
    for (int k = 0; k < n; ++k) c.faces.push_back({k, (k + 1) % n, n + (k + 1) % n, n + k});
    return c;
}

// A truncated cube in [0, 1]^3: the cube with its 8 corners cut off at 0.5 (1 - xi) along each edge (xi =
// sqrt 2 - 1, so that every edge has the same length): 24 corners, 8 triangles and 6 octagons.
CellCase truncatedCubeCase() {
    const double xi = std::sqrt(2.0) - 1.0;
    CellCase c{CellType::Polyhedron, {}, {}, 0.0, 8 * 3 + 6 * 8, "truncated cube (polyhedron)"};
    // Corner (sx, sy, sz) of the cube gives three points, each moved along one axis towards the cube's centre.
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
        std::vector<int> triangle;
        for (int axis = 0; axis < 3; ++axis) {
            glm::dvec3 q = sign;
            q[axis] *= xi;
            triangle.push_back(int(c.corners.size()));
            c.corners.push_back(0.5 + 0.5 * q);
        }
        c.faces.push_back(triangle);
    }
    // The octagons: the points on each cube face, in order of their angle about the face's centre.
    for (int axis = 0; axis < 3; ++axis)
        for (double side : {0.0, 1.0}) {
            std::vector<int> face;
            for (int i = 0; i < int(c.corners.size()); ++i)
                if (c.corners[std::size_t(i)][axis] == side) face.push_back(i);
            const int u = (axis + 1) % 3, w = (axis + 2) % 3;
            std::sort(face.begin(), face.end(), [&](int a, int b) {
                const glm::dvec3 &pa = c.corners[std::size_t(a)], &pb = c.corners[std::size_t(b)];
                return std::atan2(pa[w] - 0.5, pa[u] - 0.5) < std::atan2(pb[w] - 0.5, pb[u] - 0.5);
            });
            c.faces.push_back(face);
        }
    const double cut = 0.5 * (1.0 - xi);
    c.volume = 1.0 - 8.0 * cut * cut * cut / 6.0;
    return c;
}

std::vector<CellCase> cellCases() {
    const glm::dvec3 c000(0, 0, 0), c100(1, 0, 0), c110(1, 1, 0), c010(0, 1, 0), c001(0, 0, 1), c101(1, 0, 1),
        c111(1, 1, 1), c011(0, 1, 1);
    std::vector<CellCase> cases = {
        {CellType::Tetra, {c000, c100, c010, c001}, {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}, {0, 2, 3}}, 1.0 / 6.0},
        {CellType::Pyramid, {c000, c100, c110, c010, {0.4, 0.6, 1.0}}, {{0, 1, 2, 3}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}},
         1.0 / 3.0},
        {CellType::Wedge, {c000, c100, c010, c001, c101, c011},
         {{0, 1, 2}, {3, 4, 5}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}}, 0.5},
        {CellType::Hexahedron, {c000, c100, c110, c010, c001, c101, c111, c011},
         {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}, 1.0},
        {CellType::Voxel, {c000, c100, c010, c110, c001, c101, c011, c111},
         {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {1, 3, 7, 5}, {3, 2, 6, 7}, {2, 0, 4, 6}}, 1.0},
        // The hexahedron's cube as a polyhedron of 6 quadrilaterals (each fanned into 4 triangles).
        {CellType::Polyhedron, {c000, c100, c110, c010, c001, c101, c111, c011},
         {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}, 1.0, 24,
         "cube (polyhedron)"},
    };
    const std::size_t tets[] = {1, 2, 3, 6, 6};
    for (std::size_t i = 0; i < 5; ++i) cases[i].tets = tets[i];
    cases.push_back(prismCase(CellType::PentagonalPrism, 5));
    cases.push_back(prismCase(CellType::HexagonalPrism, 6));
    cases.push_back(truncatedCubeCase());
    return cases;
}

std::vector<std::vector<int>> facesOf(CellType type) {
    for (const CellCase& c : cellCases())
        if (c.type == type) return c.faces;
    return {};
}

// An affine map p -> kShear p + kShift (shear, scale and rotation): planar faces stay planar, a linear field
// stays linear.
const glm::dmat3 kShear(glm::dvec3(1.2, 0.1, -0.15), glm::dvec3(0.3, 1.1, 0.2), glm::dvec3(-0.2, 0.25, 1.1));
const glm::dvec3 kShift(0.3, -0.1, 0.2);
glm::dvec3 affine(const glm::dvec3& p) { return kShear * p + kShift; }

// A single cell over affine(corners) with field value(reference corner).
Volume singleCell(const CellCase& c, double (*value)(const glm::dvec3&)) {
    Volume v;
    std::vector<glm::dvec3> points;
    std::vector<float> values;
    std::vector<std::uint32_t> ids;
    for (const auto& p : c.corners) {
        ids.push_back(std::uint32_t(points.size()));
        points.push_back(affine(p));
        values.push_back(float(value(p)));
    }
    v.setPositions(points);
    v.addField("f", values);
    if (c.type == CellType::Polyhedron) {
        std::vector<std::uint32_t> stream;
        for (const auto& f : c.faces) {
            stream.push_back(std::uint32_t(f.size()));
            for (int k : f) stream.push_back(std::uint32_t(k));
        }
        v.cells.addPolyhedron(ids, stream);
    } else {
        v.cells.add(c.type, ids);
    }
    v.finalize();
    return v;
}

// Where the line a + s (b - a) is inside the convex cell with `corners` (absolute) and `faces`: clipped
// against every face plane. `margin` the smallest distance, at entry or exit, to a face plane other than the
// one crossed there (an edge or vertex hit: either side is right).
bool clipConvex(std::span<const glm::dvec3> corners, const std::vector<std::vector<int>>& faces, const Ray& ray,
                double& s0, double& s1, double* margin = nullptr) {
    glm::dvec3 centre(0.0);
    for (const glm::dvec3& q : corners) centre += q;
    centre /= double(corners.size());
    const glm::dvec3 d = ray.b - ray.a;
    std::vector<glm::dvec3> normals;
    std::vector<double> offsets;
    for (const auto& f : faces) {
        // The face's plane by Newell's normal through its corners' mean: the corners are stored in float, so a
        // face of many corners is planar only to rounding, and the plane of three of them can tilt more.
        glm::dvec3 n(0.0), p0(0.0);
        for (std::size_t k = 0; k < f.size(); ++k) {
            const glm::dvec3 &a = corners[std::size_t(f[k])], &b = corners[std::size_t(f[(k + 1) % f.size()])];
            n += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
            p0 += a / double(f.size());
        }
        n = glm::normalize(n);
        if (glm::dot(n, centre - p0) > 0) n = -n; // outward
        normals.push_back(n);
        offsets.push_back(glm::dot(n, p0));
    }
    s0 = -1e30, s1 = 1e30;
    std::size_t in = 0, out = 0;
    for (std::size_t k = 0; k < normals.size(); ++k) {
        const double dn = glm::dot(normals[k], d), gap = offsets[k] - glm::dot(normals[k], ray.a); // n.(a + s d) <= o
        if (dn == 0.0) {
            if (gap < 0) return false;
            if (margin) *margin = std::min(*margin, gap);
            continue;
        }
        const double s = gap / dn;
        if (dn < 0 && s > s0) s0 = s, in = k;
        if (dn > 0 && s < s1) s1 = s, out = k;
    }
    if (!(s1 > s0)) return false;
    if (margin)
        for (std::size_t k = 0; k < normals.size(); ++k)
            for (const auto& [s, crossed] : {std::pair{s0, in}, std::pair{s1, out}})
                if (k != crossed)
                    *margin = std::min(*margin, offsets[k] - glm::dot(normals[k], ray.a + s * d));
    return true;
}

double slanted(const glm::dvec3& p) { return 0.1 + 0.5 * p.x + 0.25 * p.y + 0.15 * p.z; }

std::vector<Camera> someViews() {
    std::vector<Camera> views;
    Bounds box;
    box.extend(affine({0, 0, 0}));
    box.extend(affine({1, 1, 1}));
    for (ViewAxis axis : {ViewAxis::PlusX, ViewAxis::MinusY, ViewAxis::PlusZ})
        views.push_back(Camera::axisView(box, axis, Projection::Orthographic));
    Camera oblique;
    oblique.eye = {3.1, 2.2, -2.3};
    oblique.centre = box.centre();
    oblique.up = {0, 0, 1};
    oblique.viewAngle = 30.0;
    views.push_back(oblique);
    oblique.eye = {-1.7, 3.4, 2.9};
    oblique.projection = Projection::Orthographic;
    oblique.parallelScale = 1.0;
    views.push_back(oblique);
    return views;
}

TEST(ReferenceRenderer, Issue17EveryCellKindFillsItsVolumeExactly) {
    for (const CellCase& c : cellCases()) {
        const Volume v = singleCell(c, slanted);
        const TetMesh mesh = TetMesh::fromVolume(v, 0);
        double sum = 0.0;
        for (const auto& t : mesh.tets)
            sum += std::abs(orientedVolume6(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]],
                                            mesh.positions[t[3]])) / 6.0;
        EXPECT_NEAR(sum, c.volume * glm::determinant(kShear), 1e-6) << c.label; // float positions
        EXPECT_EQ(mesh.flatTets, 0u) << c.label;
        EXPECT_EQ(mesh.tets.size(), c.tets) << c.label;
        // A polyhedron adds its centre and one point per face, at the means of the corners (positions and
        // values); the slanted field is linear, so they lie on it.
        const std::size_t added = c.type == CellType::Polyhedron ? 1 + c.faces.size() : 0;
        ASSERT_EQ(mesh.positions.size(), v.pointCount() + added) << c.label;
        for (std::size_t i = v.pointCount(); i < mesh.positions.size(); ++i) {
            const glm::dvec3 reference = glm::inverse(kShear) * (mesh.origin + mesh.positions[i] - kShift);
            EXPECT_NEAR(mesh.values[i], slanted(reference), 1e-6) << c.label << " point " << i;
        }
    }
}

TEST(ReferenceRenderer, Issue17ACubeAsAPolyhedronRendersAsTheHexahedron) {
    const std::vector<CellCase> cases = cellCases();
    const auto find = [&](const std::string& label) {
        return *std::find_if(cases.begin(), cases.end(), [&](const CellCase& c) { return c.label == label; });
    };
    TransferFunction ramp = TransferFunction::ramp(0.0, 1.0, 0.9);
    ramp.unitDistance = 0.4;
    const TetMesh hexahedron = TetMesh::fromVolume(singleCell(find("hexahedron"), slanted), 0);
    const TetMesh polyhedron = TetMesh::fromVolume(singleCell(find("cube (polyhedron)"), slanted), 0);
    const CompositorSettings settings = sized(40, 36);
    for (const Camera& camera : someViews()) {
        const ImageRgba a = ReferenceRenderer::render(hexahedron, camera, ramp, settings);
        const ImageRgba b = ReferenceRenderer::render(polyhedron, camera, ramp, settings);
        double worst = 0.0, coverage = 0.0;
        for (int row = 0; row < settings.height; ++row)
            for (int col = 0; col < settings.width; ++col) {
                worst = std::max(worst, maxAbs(glm::dvec4(a.at(col, row)), glm::dvec4(b.at(col, row))));
                coverage += a.at(col, row).w > 0.0f;
            }
        EXPECT_LT(worst, 2e-6);
        EXPECT_GT(coverage, 100.0);
    }
}

TEST(ReferenceRenderer, Issue17EveryCellKindMatchesTheClosedFormFromEveryView) {
    // Constant field: alpha = 1 - exp(-sigma chord). Linear field: the tets reproduce it, so the ray's value
    // is linear from entry to exit and the pixel is one segment integral (itself checked against Riemann
    // sums above).
    TransferFunction ramp = TransferFunction::ramp(0.0, 1.0, 0.9);
    ramp.colors = {{0.0, {0, 0, 1}}, {0.4, {0, 1, 0}}, {1.0, {1, 0, 0}}};
    ramp.opacities = {{0.0, 0.2}, {0.6, 0.9}, {1.0, 0.5}};
    ramp.unitDistance = 0.4;
    const TransferFunction constant = constantTf({0.2, 0.6, 1.0}, 0.7, 0.5);
    const CompositorSettings settings = sized(40, 36);
    double worst = 0.0;
    for (const CellCase& c : cellCases()) {
        for (bool linear : {false, true}) {
            const Volume v = singleCell(c, linear ? slanted : constantHalf);
            std::vector<glm::dvec3> corners; // as stored (float offsets from the origin)
            for (std::size_t i = 0; i < v.pointCount(); ++i) corners.push_back(v.absolutePosition(i));
            const TetMesh mesh = TetMesh::fromVolume(v, 0);
            const TransferFunction& tf = linear ? ramp : constant;
            int view = 0;
            for (const Camera& camera : someViews()) {
                const ImageRgba image = ReferenceRenderer::render(mesh, camera, tf, settings);
                int inside = 0;
                double err = 0.0;
                for (int row = 0; row < settings.height; ++row)
                    for (int col = 0; col < settings.width; ++col) {
                        const Ray ray = pixelRay(camera, settings, col, row);
                        double margin = 1e30, s0 = 0.0, s1 = 0.0;
                        const bool hit = clipConvex(corners, c.faces, ray, s0, s1, &margin);
                        if (margin < 1e-6) continue; // grazes an edge: either side is right
                        glm::dvec4 expected(0.0);
                        if (hit) {
                            const glm::dvec3 d = ray.b - ray.a;
                            const double length = (s1 - s0) * glm::length(d);
                            // The field at a point of the cell: the reference field at its preimage.
                            const auto field = [&](const glm::dvec3& q) {
                                return linear ? slanted(glm::inverse(kShear) * (q - kShift)) : 0.5;
                            };
                            expected = ReferenceRenderer::integrateSegment(tf, field(ray.a + s0 * d), field(ray.a + s1 * d),
                                                                           length);
                            if (!linear) {
                                EXPECT_NEAR(expected.w, -std::expm1(-1.4 * length), 1e-14);
                            }
                            ++inside;
                        }
                        err = std::max(err, maxAbs(glm::dvec4(image.at(col, row)), expected));
                    }
                EXPECT_GT(inside, 40) << c.label << " view " << view;
                EXPECT_LT(err, 2e-6) << c.label << (linear ? " linear" : " constant") << " view " << view;
                worst = std::max(worst, err);
                ++view;
            }
        }
    }
    std::printf("single cells of every kind (prisms and polyhedra included), constant and linear fields, 5 views: "
                "max |error| %.3g\n", worst);
}

TEST(ReferenceRenderer, Issue17CellsSharingAQuadFaceLeaveNoCrack) {
    // Two cells on either side of the square x = 1, (y, z) in [0, 1]^2, split along different diagonals of
    // it (the splits are not conforming). Rays along the face (x = 1 exactly, looking down z) must count
    // exactly one side; rays through it (looking along x, on its diagonals too) both.
    const auto p = [](double x, double y, double z) { return glm::dvec3(x, y, z); };
    struct Side {
        CellType type;
        std::vector<glm::dvec3> corners;
    };
    // Left cells (x in [0, 1]) and right cells (x in [1, 2]); every one spans z in [0, 1] on the face.
    const std::vector<Side> left = {
        {CellType::Hexahedron, {p(0, 0, 0), p(1, 0, 0), p(1, 1, 0), p(0, 1, 0), p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1)}},
        {CellType::Wedge, {p(0, 0, 0), p(1, 0, 0), p(1, 1, 0), p(0, 0, 1), p(1, 0, 1), p(1, 1, 1)}},
        {CellType::Pyramid, {p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1), p(0, 0.5, 0.5)}},
    };
    const std::vector<Side> right = {
        // corner 0 at (1, 1, 0): the 0-6 split puts this face's diagonal elsewhere than the left hexahedron's
        {CellType::Hexahedron, {p(1, 1, 0), p(2, 1, 0), p(2, 0, 0), p(1, 0, 0), p(1, 1, 1), p(2, 1, 1), p(2, 0, 1), p(1, 0, 1)}},
        {CellType::Voxel, {p(1, 0, 0), p(2, 0, 0), p(1, 1, 0), p(2, 1, 0), p(1, 0, 1), p(2, 0, 1), p(1, 1, 1), p(2, 1, 1)}},
        {CellType::Wedge, {p(1, 0, 0), p(2, 0, 0), p(1, 1, 0), p(1, 0, 1), p(2, 0, 1), p(1, 1, 1)}},
        {CellType::Pyramid, {p(1, 1, 0), p(1, 1, 1), p(1, 0, 1), p(1, 0, 0), p(2, 0.5, 0.5)}},
    };
    const double sigma = 0.5;
    for (const Side& a : left)
        for (const Side& b : right) {
            Volume v;
            std::vector<glm::dvec3> points = a.corners;
            points.insert(points.end(), b.corners.begin(), b.corners.end());
            v.setPositions(points);
            v.addField("f", std::vector<float>(points.size(), 0.5f));
            std::vector<std::uint32_t> ia(a.corners.size()), ib(b.corners.size());
            for (std::size_t i = 0; i < ia.size(); ++i) ia[i] = std::uint32_t(i);
            for (std::size_t i = 0; i < ib.size(); ++i) ib[i] = std::uint32_t(ia.size() + i);
            v.cells.add(a.type, ia);
            v.cells.add(b.type, ib);
            v.finalize();
            const TetMesh mesh = TetMesh::fromVolume(v, 0);
            const std::string name = std::string(cellTypeName(a.type)) + " | " + std::string(cellTypeName(b.type));
            const TransferFunction tf = constantTf({1, 1, 1}, sigma, 1.0);
            // Along the face, looking down z: pixel centres at x = 0.5 k, y = 0.125 + 0.25 j.
            Camera down;
            down.projection = Projection::Orthographic;
            down.centre = {1.0, 0.5, 0.5};
            down.eye = {1.0, 0.5, 10.0};
            down.parallelScale = 1.0; // 8 x 8 pixels of 0.25: centres at x = 0.125 + ..., shifted below
            down.centre.x = 1.0 - 0.125; // a column of centres exactly on x = 1
            down.eye.x = down.centre.x;
            const ImageRgba along = ReferenceRenderer::render(mesh, down, tf, sized(8, 8));
            const float one = float(-std::expm1(-sigma * 1.0));
            for (int row = 0; row < 8; ++row) {
                const double y = 0.5 + 1.0 - 0.25 * (row + 0.5);
                if (!(y > 0.0 && y < 1.0)) continue;
                EXPECT_NEAR(along.at(4, row).w, one, 1e-6) << name << ": ray along the face at y = " << y;
            }
            // Through the face, looking along -x, pixel centres on a grid that holds both face diagonals.
            Camera side;
            side.projection = Projection::Orthographic;
            side.centre = {1.0, 0.5, 0.5};
            side.eye = {10.0, 0.5, 0.5};
            side.up = {0, 0, 1};
            side.parallelScale = 0.5; // 8 x 8 pixels of 0.125 over the face
            const ImageRgba through = ReferenceRenderer::render(mesh, side, tf, sized(8, 8));
            int covered = 0;
            for (int row = 0; row < 8; ++row)
                for (int col = 0; col < 8; ++col) {
                    // Expected: the sum of the two cells' chords along the ray.
                    const Ray ray = pixelRay(side, sized(8, 8), col, row);
                    double length = 0.0, margin = 1e30;
                    for (const Side* cell : {&a, &b}) {
                        double s0 = 0.0, s1 = 0.0;
                        if (clipConvex(cell->corners, facesOf(cell->type), ray, s0, s1, &margin))
                            length += (s1 - s0) * glm::length(ray.b - ray.a);
                    }
                    if (margin < 1e-9) continue; // along an outer edge of a cell
                    EXPECT_NEAR(through.at(col, row).w, -std::expm1(-sigma * length), 1e-6)
                        << name << " pixel " << col << "," << row;
                    covered += length > 0.0;
                }
            EXPECT_GE(covered, 32) << name;
        }
}

TEST(ReferenceRenderer, NonConvexMeshCountsEveryPiece) {
    // Two cubes along the view axis with a gap between them, and a third beside them.
    Volume a = hexGrid({1, 1, 1}, {0, 0, 0}, {1, 1, 1}, constantHalf);
    TetMesh mesh = TetMesh::fromVolume(a, 0);
    const auto append = [&](glm::dvec3 offset) {
        const std::uint32_t base = std::uint32_t(mesh.positions.size());
        const TetMesh piece = TetMesh::fromVolume(a, 0);
        for (const auto& p : piece.positions) mesh.positions.push_back(p + offset);
        mesh.values.insert(mesh.values.end(), piece.values.begin(), piece.values.end());
        for (auto t : piece.tets) mesh.tets.push_back({t[0] + base, t[1] + base, t[2] + base, t[3] + base});
    };
    append({0, 0, 2.5});  // in front of the first along z (gap 1.5)
    append({2.0, 0, 0}); // beside it (gap 1 in x)
    Camera camera;
    camera.projection = Projection::Orthographic;
    camera.eye = {1.5, 0.5, 10.0};
    camera.centre = {1.5, 0.5, 0.0};
    camera.parallelScale = 1.0; // 3 x 2 units on 30 x 20 pixels: 0.1 units per pixel
    const ImageRgba image = ReferenceRenderer::render(mesh, camera, constantTf({1, 1, 1}, 0.3, 1.0), sized(30, 20));
    EXPECT_NEAR(image.at(5, 10).w, -std::expm1(-0.3 * 2.0), 1e-6);  // through both stacked cubes
    EXPECT_EQ(image.at(15, 10).w, 0.0f);                            // the gap beside
    EXPECT_NEAR(image.at(25, 10).w, -std::expm1(-0.3 * 1.0), 1e-6); // the cube beside
}

TEST(ReferenceRenderer, FlatTetsAndOrientationFlipsChangeNothing) {
    const TetMesh base = TetMesh::fromVolume(hexGrid({2, 2, 2}, {0, 0, 0}, {1, 1, 1}, alongZ), 0);
    TransferFunction tf = TransferFunction::ramp(0.0, 1.0, 0.8);
    Camera camera = Camera::isometric(base.bounds());
    const CompositorSettings s = sized(40, 40);
    const ImageRgba reference = ReferenceRenderer::render(base, camera, tf, s);
    TetMesh flipped = base;
    for (auto& t : flipped.tets) std::swap(t[1], t[2]);
    EXPECT_TRUE(bitwiseEqual(ReferenceRenderer::render(flipped, camera, tf, s), reference));
    TetMesh withFlat = base;
    // Flat tets: four coplanar vertices on a cube face, and three collinear plus one.
    withFlat.tets.push_back({0, 1, 3, 4});   // grid points (0,0,0), (1,0,0)... all on z = 0 plane
    withFlat.tets.push_back({0, 1, 2, 9});   // 0, 1, 2 collinear along x
    withFlat.tets.push_back({13, 13, 13, 13}); // one point
    for (std::size_t k = base.tets.size(); k < withFlat.tets.size(); ++k) {
        const auto& t = withFlat.tets[k];
        ASSERT_EQ(orientedVolume6(withFlat.positions[t[0]], withFlat.positions[t[1]], withFlat.positions[t[2]],
                                  withFlat.positions[t[3]]), 0.0);
    }
    EXPECT_TRUE(bitwiseEqual(ReferenceRenderer::render(withFlat, camera, tf, s), reference));
}

TEST(ReferenceRenderer, NanValuesAreTransparent) {
    Volume v = hexGrid({2, 1, 1}, {0, 0, 0}, {2, 1, 1}, constantHalf);
    // NaN on the x = 2 face: the right cube's tets touching it go.
    for (std::size_t i = 0; i < v.pointCount(); ++i)
        if (v.positions[i].x + v.origin.x > 1.5) v.fields[0].values[i] = std::numeric_limits<float>::quiet_NaN();
    v.finalize();
    const TetMesh mesh = TetMesh::fromVolume(v, 0);
    EXPECT_GT(mesh.nonFiniteTets, 0u);
    const Camera camera = Camera::axisView(mesh.bounds(), ViewAxis::MinusZ, Projection::Orthographic);
    const ImageRgba image = ReferenceRenderer::render(mesh, camera, constantTf({1, 1, 1}, 0.5, 1.0), sized(40, 40));
    double sum = 0.0;
    for (const auto& p : image.pixels()) {
        ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.w));
        sum += p.w;
    }
    EXPECT_GT(sum, 0.0);
    // A ray through the right cube near x = 1.9 crosses only tets with a NaN vertex.
    const int col = int(std::lround((1.9 - 1.0) / camera.parallelScale * 20.0 + 19.5));
    EXPECT_EQ(image.at(col, 20).w, 0.0f);
}

TEST(ReferenceRenderer, ThreadCountDoesNotChangeABit) {
    const Volume v = generateDemoScene({DemoScene::MarschnerLobb, 3000, 7, false});
    const TetMesh mesh = TetMesh::fromVolume(v, 0);
    TransferFunction tf = TransferFunction::ramp(0.0, 1.0, 1.0);
    tf.unitDistance = 0.2;
    const Camera camera = Camera::isometric(mesh.bounds());
    const ImageRgba one = ReferenceRenderer::render(mesh, camera, tf, sized(77, 53, 1));
    for (int threads : {2, 3, 8}) EXPECT_TRUE(bitwiseEqual(ReferenceRenderer::render(mesh, camera, tf, sized(77, 53, threads)), one));
}

TEST(ReferenceRenderer, DelaunayOfAPointCloudRendersFinitePixels) {
    const Volume v = generateDemoScene({DemoScene::Halos, 2000, 3, false});
    const TetMesh mesh = TetMesh::fromVolume(v, 0);
    EXPECT_TRUE(mesh.fromDelaunay);
    EXPECT_GT(mesh.tets.size(), 2000u);
    const FieldStats& st = v.fields[0].stats;
    TransferFunction tf = TransferFunction::ramp(st.min, st.max, 1.0);
    tf.scale = ScalarScale::Log;
    tf.rangeMin = std::max(st.min, st.max * 1e-6);
    tf.unitDistance = v.bounds().diagonal() / 20.0;
    ReferenceStats stats;
    const ImageRgba image = ReferenceRenderer::render(mesh, Camera::isometric(mesh.bounds()), tf, sized(48, 48), &stats);
    double alpha = 0.0;
    for (const auto& p : image.pixels()) {
        ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.w));
        ASSERT_GE(p.w, 0.0f);
        ASSERT_LE(p.w, 1.0f);
        alpha += p.w;
    }
    EXPECT_GT(alpha, 0.0);
    EXPECT_GT(stats.intervals, 0u);
    EXPECT_EQ(stats.skippedTets, 0u);
}

TEST(ReferenceRenderer, RegionsOfAFrameEqualTheWholeFrame) {
    const TetMesh mesh = TetMesh::fromVolume(hexGrid({3, 2, 2}, {0, 0, 0}, {1.5, 1, 1}, alongZ), 0);
    const TransferFunction tf = TransferFunction::ramp(0.0, 1.0, 1.0);
    const Camera camera = Camera::isometric(mesh.bounds());
    const ImageRgba whole = ReferenceRenderer::render(mesh, camera, tf, sized(50, 40));
    CompositorSettings region = sized(20, 15);
    region.frameWidth = 50;
    region.frameHeight = 40;
    region.regionX = 23;
    region.regionY = 11;
    const ImageRgba part = ReferenceRenderer::render(mesh, camera, tf, region);
    double err = 0.0;
    for (int row = 0; row < 15; ++row)
        for (int col = 0; col < 20; ++col)
            err = std::max(err, double(std::abs(part.at(col, row).w - whole.at(col + 23, row + 11).w)));
    EXPECT_LT(err, 1e-5);
}

TEST(ReferenceRenderer, InvalidInputsThrow) {
    const TetMesh mesh = TetMesh::fromVolume(hexGrid({1, 1, 1}, {0, 0, 0}, {1, 1, 1}, alongZ), 0);
    TransferFunction tf = TransferFunction::ramp(0.0, 1.0);
    EXPECT_THROW(ReferenceRenderer::render(mesh, Camera::isometric(mesh.bounds()), tf, sized(0, 10)), RangeError);
    Camera bad;
    bad.eye = bad.centre;
    EXPECT_THROW(ReferenceRenderer::render(mesh, bad, tf, sized(10, 10)), RangeError);
    tf.unitDistance = 0.0;
    EXPECT_THROW(ReferenceRenderer::render(mesh, Camera::isometric(mesh.bounds()), tf, sized(10, 10)), RangeError);
}

// The previewer (FramePipeline + CpuCompositor) against the reference on a constant-field cube.
TEST(ReferenceRenderer, PreviewerMatchesTheReferenceOnAConstantCube) {
    const auto volume = std::make_shared<const Volume>(hexGrid({10, 10, 10}, {-1, -1, -1}, {1, 1, 1}, constantHalf));
    const TetMesh mesh = TetMesh::fromVolume(*volume, 0);
    const TransferFunction tf = constantTf({0.9, 0.6, 0.3}, 0.6, 1.0);
    const auto table = std::make_shared<const TransferTable>(tf);
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        const Camera camera = Camera::axisView(volume->bounds(), ViewAxis::PlusZ, projection);
        const CompositorSettings s = sized(64, 64);
        FramePipeline pipeline;
        pipeline.setVolume(volume, 0);
        pipeline.setTransferTable(table);
        CpuCompositor cpu(s);
        cpu.setTransferTable(table);
        pipeline.render(camera, cpu);
        const ImageRgba reference = ReferenceRenderer::render(mesh, camera, tf, s);
        // Rays that cross the cube from its front face to its back face: there the previewer's slabs hold
        // the whole chord. Rays through the side walls are where the previewer's known bias lies (a slab
        // counts its full thickness where the ray enters or leaves the data partway through it).
        std::vector<std::uint8_t> through(reference.pixelCount(), 0);
        for (int row = 0; row < s.height; ++row)
            for (int col = 0; col < s.width; ++col) {
                const Ray ray = pixelRay(camera, s, col, row);
                const glm::dvec3 d = ray.b - ray.a;
                const double full = 2.0 * glm::length(d) / std::abs(d.z);
                through[std::size_t(row) * std::size_t(s.width) + std::size_t(col)] =
                    std::abs(chord(ray, volume->bounds()) - full) < 1e-9 * full;
            }
        const ImageDifference all = compareImages(cpu.image(), reference);
        const ImageDifference inside = compareImages(cpu.image(), reference, through);
        std::printf("previewer vs reference, constant cube, %s: %zu front-to-back pixels RMSE %.3g max %.3g; "
                    "all pixels RMSE %.3g max %.3g\n",
                    projection == Projection::Perspective ? "perspective" : "orthographic", inside.pixels,
                    inside.rmse, inside.maxError, all.rmse, all.maxError);
        EXPECT_GT(inside.pixels, 1000u);
        EXPECT_LT(inside.maxError, 1e-3);
        if (projection == Projection::Orthographic) {
            EXPECT_LT(all.maxError, 1e-3);
        }
    }
}

// Real data: the blunt fin's 187,395 tets. Prints the render times (no timed assertion).
TEST(ReferenceRenderer, BluntFinTetsRenderFinitePixels) {
    SLABCAST_REQUIRE_DATA(path, "bluntfin/bluntfin_tets.vtu");
    const Volume v = readVolume(path);
    std::size_t field = 0;
    for (std::size_t i = 0; i < v.fields.size(); ++i)
        if (v.fields[i].name == "Density") field = i;
    const TetMesh mesh = TetMesh::fromVolume(v, field);
    EXPECT_EQ(mesh.tets.size() + mesh.flatTets + mesh.nonFiniteTets, 187395u);
    const FieldStats& st = v.fields[field].stats;
    TransferFunction tf = TransferFunction::ramp(st.min, st.max, 1.0);
    tf.opacities = {{0.0, 0.0}, {0.3, 0.05}, {0.6, 0.6}, {1.0, 1.0}};
    tf.unitDistance = v.bounds().diagonal() / 50.0;
    const Camera camera = Camera::isometric(v.bounds());
    const int sizes[] = {256, 512};
    for (int size : sizes) {
        ReferenceStats stats;
        const ImageRgba image = ReferenceRenderer::render(mesh, camera, tf, sized(size, size, 2), &stats);
        double alpha = 0.0;
        for (const auto& p : image.pixels()) {
            ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.w));
            alpha += p.w;
        }
        EXPECT_GT(alpha, 0.0);
        std::printf("bluntfin_tets %dx%d, 2 threads: %.2f s, %zu intervals, %zu flat tets dropped\n", size, size,
                    stats.seconds, stats.intervals, mesh.flatTets);
    }
}

// Writes the inputs and the reference image of post.vtk for tests/interop/paraview_projected_tetra.py
// (ParaView's Projected tetra on the same data, camera and transfer function). Runs only when the
// environment variable SLABCAST_PARAVIEW_DUMP names a folder.
TEST(ReferenceRenderer, DumpForParaViewComparison) {
    const char* dir = std::getenv("SLABCAST_PARAVIEW_DUMP");
    if (!dir) GTEST_SKIP() << "set SLABCAST_PARAVIEW_DUMP to a folder to write the ParaView comparison inputs";
    SLABCAST_REQUIRE_DATA(path, "post/post.vtk");
    const Volume v = readVolume(path);
    const TetMesh mesh = TetMesh::fromVolume(v, 0);
    const FieldStats& st = v.fields[0].stats;
    TransferFunction tf;
    tf.rangeMin = st.min;
    tf.rangeMax = st.max;
    tf.colors = {{0.0, {0.1, 0.2, 0.9}}, {0.35, {0.2, 0.9, 0.4}}, {0.7, {1.0, 0.8, 0.1}}, {1.0, {0.9, 0.1, 0.1}}};
    tf.opacities = {{0.0, 0.05}, {0.4, 0.3}, {0.55, 0.9}, {0.8, 0.2}, {1.0, 1.0}};
    tf.unitDistance = v.bounds().diagonal() / 20.0;
    const Camera camera = Camera::isometric(v.bounds());
    const int size = 256;
    const ImageRgba image = ReferenceRenderer::render(mesh, camera, tf, sized(size, size, 2));
    const std::filesystem::path out(dir);
    std::ofstream raw(out / "reference.rgba", std::ios::binary);
    raw.write(reinterpret_cast<const char*>(image.pixels().data()), std::streamsize(image.pixelCount() * sizeof(glm::vec4)));
    std::ofstream cfg(out / "config.json");
    cfg.precision(17);
    const auto vec = [&](const glm::dvec3& p) { cfg << "[" << p.x << ", " << p.y << ", " << p.z << "]"; };
    cfg << "{\"data\": \"" << path.string() << "\", \"field\": \"" << v.fields[0].name << "\", \"width\": " << size
        << ", \"height\": " << size << ", \"unitDistance\": " << tf.unitDistance << ",\n \"position\": ";
    vec(camera.eye);
    cfg << ", \"focalPoint\": ";
    vec(camera.centre);
    cfg << ", \"viewUp\": ";
    vec(camera.up);
    cfg << ", \"viewAngle\": " << camera.viewAngle << ",\n \"rgbPoints\": [";
    for (std::size_t i = 0; i < tf.colors.size(); ++i) {
        const auto& c = tf.colors[i];
        cfg << (i ? ", " : "") << tf.rangeMin + c.t * (tf.rangeMax - tf.rangeMin) << ", " << c.rgb.x << ", " << c.rgb.y
            << ", " << c.rgb.z;
    }
    cfg << "],\n \"points\": [";
    for (std::size_t i = 0; i < tf.opacities.size(); ++i) {
        const auto& o = tf.opacities[i];
        cfg << (i ? ", " : "") << tf.rangeMin + o.t * (tf.rangeMax - tf.rangeMin) << ", " << o.opacity << ", 0.5, 0.0";
    }
    cfg << "]}\n";
    EXPECT_TRUE(cfg.good() && raw.good());
}

} // namespace
} // namespace slabcast
