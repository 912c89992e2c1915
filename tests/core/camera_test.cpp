// SPDX-License-Identifier: BSD-3-Clause
// Tests of the camera (model/camera): view and projection matrices, near/far, standard views, validation.
#include "test_support.h"

#include "data/error.h"
#include "model/camera.h"

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include <array>
#include <cmath>
#include <vector>
#include <limits>
#include <random>

namespace slabcast {
namespace {

// Uniform in [lo, hi) from one raw draw.
double uniform(std::mt19937& rng, double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
}

glm::dvec3 randomVector(std::mt19937& rng, double lo, double hi) {
    return {uniform(rng, lo, hi), uniform(rng, lo, hi), uniform(rng, lo, hi)};
}

glm::dvec3 toView(const glm::dmat4& m, const glm::dvec3& p) {
    return glm::dvec3(m * glm::dvec4(p, 1.0));
}

glm::dvec3 toNdc(const glm::dmat4& m, const glm::dvec3& p) {
    const glm::dvec4 c = m * glm::dvec4(p, 1.0);
    return glm::dvec3(c) / c.w;
}

Bounds box(glm::dvec3 lo, glm::dvec3 hi) {
    Bounds b;
    b.extend(lo);
    b.extend(hi);
    return b;
}

std::array<glm::dvec3, 8> corners(const Bounds& b) {
    std::array<glm::dvec3, 8> c;
    for (int i = 0; i < 8; ++i)
        c[i] = {(i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z};
    return c;
}

void expectNear(const glm::dvec3& a, const glm::dvec3& b, double tolerance) {
    EXPECT_NEAR(a.x, b.x, tolerance);
    EXPECT_NEAR(a.y, b.y, tolerance);
    EXPECT_NEAR(a.z, b.z, tolerance);
}

TEST(Camera, CentreMapsToMinusDistanceOnTheAxis) {
    std::mt19937 rng(11);
    for (int trial = 0; trial < 200; ++trial) {
        Camera camera;
        camera.eye = randomVector(rng, -100, 100);
        camera.centre = randomVector(rng, -100, 100);
        camera.up = randomVector(rng, -1, 1);
        const double d = camera.distance();
        const glm::dmat4 view = camera.viewMatrix();
        expectNear(toView(view, camera.centre), {0, 0, -d}, 1e-9 * d);
        expectNear(toView(view, camera.eye), {0, 0, 0}, 1e-9 * d);
        // Rigid: lengths are kept.
        const glm::dvec3 a = randomVector(rng, -50, 50), b = randomVector(rng, -50, 50);
        EXPECT_NEAR(glm::length(toView(view, a) - toView(view, b)), glm::length(a - b), 1e-9);
        // Up lies in the view's y-z plane, pointing up.
        const glm::dvec3 upView = glm::dvec3(view * glm::dvec4(camera.up, 0.0));
        EXPECT_NEAR(upView.x, 0.0, 1e-9);
        EXPECT_GT(upView.y, 0.0);
    }
}

TEST(Camera, AxisViewsLookAlongTheirAxis) {
    const Bounds b = box({-1, -2, -3}, {3, 2, 1});
    const std::array<std::pair<ViewAxis, glm::dvec3>, 6> axes{{{ViewAxis::PlusX, {1, 0, 0}},
                                                               {ViewAxis::MinusX, {-1, 0, 0}},
                                                               {ViewAxis::PlusY, {0, 1, 0}},
                                                               {ViewAxis::MinusY, {0, -1, 0}},
                                                               {ViewAxis::PlusZ, {0, 0, 1}},
                                                               {ViewAxis::MinusZ, {0, 0, -1}}}};
    for (const auto& [axis, dir] : axes) {
        SCOPED_TRACE(std::string(viewAxisName(axis)));
        for (Projection projection : {Projection::Perspective, Projection::Orthographic}) {
            const Camera camera = Camera::axisView(b, axis, projection);
            expectNear(camera.viewDirection(), dir, 1e-15);
            expectNear(camera.centre, b.centre(), 1e-15);
            // A step along the axis is a step along -z in view space.
            const glm::dmat4 view = camera.viewMatrix();
            expectNear(toView(view, camera.centre + dir) - toView(view, camera.centre), {0, 0, -1}, 1e-12);
            const glm::dvec3 expectedUp = dir.z != 0 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
            expectNear(glm::dvec3(view * glm::dvec4(expectedUp, 0.0)), {0, 1, 0}, 1e-12);
        }
    }
    EXPECT_EQ(viewAxisName(ViewAxis::MinusY), "-y");
}

TEST(Camera, IsometricLooksDownTheDiagonalAndFramesTheBox) {
    const Bounds b = box({10, 20, 30}, {12, 25, 31});
    for (Projection projection : {Projection::Perspective, Projection::Orthographic}) {
        const Camera camera = Camera::isometric(b, projection, 40.0);
        expectNear(camera.viewDirection(), glm::normalize(glm::dvec3(-1, -1, -1)), 1e-12);
        EXPECT_GT(camera.eye.x, b.max.x); // the eye is towards the +x +y +z corner
        EXPECT_GT(camera.eye.y, b.max.y);
        EXPECT_GT(camera.eye.z, b.max.z);
        const NearFar nf = camera.nearFar(b);
        const glm::dmat4 m =
            camera.projectionMatrix(1.0, nf.nearDistance, nf.farDistance) * camera.viewMatrix();
        double extent = 0.0;
        for (const glm::dvec3& c : corners(b)) {
            const glm::dvec3 ndc = toNdc(m, c);
            EXPECT_LE(std::abs(ndc.x), 1.0);
            EXPECT_LE(std::abs(ndc.y), 1.0);
            EXPECT_LE(std::abs(ndc.z), 1.0);
            extent = std::max({extent, std::abs(ndc.x), std::abs(ndc.y)});
        }
        EXPECT_GT(extent, 0.4); // framed, not a speck
    }
}

TEST(Camera, PerspectiveProjectionMapsNearAndFarAndTheAngle) {
    Camera camera;
    camera.eye = {0, 0, 10};
    camera.centre = {0, 0, 0};
    camera.viewAngle = 90.0;
    const glm::dmat4 m = camera.projectionMatrix(2.0, 1.0, 100.0) * camera.viewMatrix();
    expectNear(toNdc(m, {0, 0, 9}), {0, 0, -1}, 1e-12);                     // on the near plane
    expectNear(toNdc(m, {0, 0, -90}), {0, 0, 1}, 1e-12);                    // on the far plane
    expectNear(toNdc(m, {0, 5, 5}), {0, 1, toNdc(m, {0, 0, 5}).z}, 1e-12);  // 45 degrees up: the top edge
    expectNear(toNdc(m, {10, 0, 5}), {1, 0, toNdc(m, {0, 0, 5}).z}, 1e-12); // aspect 2: twice as wide
}

TEST(Camera, OrthographicProjectionUsesTheParallelScale) {
    Camera camera;
    camera.eye = {0, 0, 10};
    camera.projection = Projection::Orthographic;
    camera.parallelScale = 4.0;
    const glm::dmat4 m = camera.projectionMatrix(1.5, -5.0, 20.0) * camera.viewMatrix(); // near may be < 0
    expectNear(toNdc(m, {6, 4, 15}), {1, 1, -1}, 1e-12);
    expectNear(toNdc(m, {-6, -4, -10}), {-1, -1, 1}, 1e-12);
}

TEST(Camera, NearFarIsTightAroundTheBox) {
    std::mt19937 rng(5);
    for (int trial = 0; trial < 100; ++trial) {
        const glm::dvec3 lo = randomVector(rng, -10, 0), hi = lo + randomVector(rng, 0.1, 5);
        const Bounds b = box(lo, hi);
        Camera camera;
        camera.centre = b.centre();
        camera.eye = b.centre() + glm::normalize(randomVector(rng, -1, 1)) * (b.diagonal() + 1.0);
        camera.up = randomVector(rng, -1, 1);
        const glm::dmat4 view = camera.viewMatrix();
        double nearest = std::numeric_limits<double>::infinity(), farthest = 0;
        for (const glm::dvec3& c : corners(b)) {
            nearest = std::min(nearest, -toView(view, c).z);
            farthest = std::max(farthest, -toView(view, c).z);
        }
        for (Projection projection : {Projection::Perspective, Projection::Orthographic}) {
            camera.projection = projection;
            const NearFar nf = camera.nearFar(b);
            EXPECT_LT(nf.nearDistance, nearest);
            EXPECT_GT(nf.farDistance, farthest);
            EXPECT_NEAR(nf.nearDistance, nearest, 1e-4 * b.diagonal());
            EXPECT_NEAR(nf.farDistance, farthest, 1e-4 * b.diagonal());
        }
    }
}

TEST(Camera, NearFarDegenerateBoxes) {
    Camera camera;
    camera.eye = {0, 0, 10};
    // Eye inside the box: perspective near stays positive, orthographic may go behind the eye.
    const Bounds around = box({-1, -1, 5}, {1, 1, 15});
    NearFar nf = camera.nearFar(around);
    EXPECT_GT(nf.nearDistance, 0.0);
    EXPECT_NEAR(nf.farDistance, 5.0, 1e-4);
    camera.projection = Projection::Orthographic;
    nf = camera.nearFar(around);
    EXPECT_NEAR(nf.nearDistance, -5.0, 1e-4);
    camera.projection = Projection::Perspective;
    // Empty box (an empty volume): a valid range, no error.
    nf = camera.nearFar(Bounds{});
    EXPECT_GT(nf.nearDistance, 0.0);
    EXPECT_LT(nf.nearDistance, nf.farDistance);
    // Flat along the view direction (a single point, or a plane facing the eye): near < far still.
    nf = camera.nearFar(box({0, 0, 0}, {0, 0, 0}));
    EXPECT_LT(nf.nearDistance, 10.0);
    EXPECT_GT(nf.farDistance, 10.0);
    EXPECT_NO_THROW(camera.projectionMatrix(1.0, nf.nearDistance, nf.farDistance));
    // Wholly behind the eye.
    nf = camera.nearFar(box({-1, -1, 20}, {1, 1, 30}));
    EXPECT_GT(nf.nearDistance, 0.0);
    EXPECT_LT(nf.nearDistance, nf.farDistance);
}

TEST(Camera, FramingOfEmptyAndSinglePointBoxes) {
    const Camera empty = Camera::axisView(Bounds{}, ViewAxis::MinusZ);
    EXPECT_NO_THROW(empty.validate());
    expectNear(empty.centre, {0, 0, 0}, 0.0);
    const Camera single =
        Camera::axisView(box({1e6, 1e6, 1e6}, {1e6, 1e6, 1e6}), ViewAxis::PlusX, Projection::Orthographic);
    EXPECT_NO_THROW(single.validate());
    EXPECT_EQ(single.parallelScale, 1.0);
    EXPECT_GT(single.distance(), 0.0);
}

TEST(Camera, InvalidCamerasThrowRangeError) {
    const Camera good;
    EXPECT_NO_THROW(good.validate());
    auto expectThrow = [](Camera c) {
        EXPECT_THROW(c.validate(), RangeError);
        EXPECT_THROW(c.viewMatrix(), RangeError);
        EXPECT_THROW(c.nearFar(Bounds{}), RangeError);
    };
    Camera c = good;
    c.eye = c.centre; // no view direction
    expectThrow(c);
    c = good;
    c.up = {0, 0, 3}; // parallel to the view direction
    expectThrow(c);
    c.up = {0, 0, -1e-3}; // antiparallel, short
    expectThrow(c);
    c.up = {0, 0, 0};
    expectThrow(c);
    for (double angle : {0.0, 180.0, -10.0, 200.0, std::numeric_limits<double>::quiet_NaN()}) {
        c = good;
        c.viewAngle = angle;
        expectThrow(c);
    }
    c = good;
    c.parallelScale = 0.0;
    expectThrow(c);
    c = good;
    c.eye.x = std::numeric_limits<double>::quiet_NaN();
    expectThrow(c);
    c = good;
    c.centre.y = std::numeric_limits<double>::infinity();
    expectThrow(c);
    EXPECT_THROW(Camera::axisView(Bounds{}, ViewAxis::PlusZ, Projection::Perspective, 180.0), RangeError);
    try {
        c = good;
        c.viewAngle = 190.0;
        c.validate();
        FAIL() << "no throw";
    } catch (const RangeError& e) {
        EXPECT_NE(std::string(e.what()).find("(0, 180)"), std::string::npos) << e.what();
    }
}

TEST(Camera, ProjectionMatrixRejectsBadRanges) {
    Camera camera;
    EXPECT_THROW(camera.projectionMatrix(0.0, 1, 10), RangeError);
    EXPECT_THROW(camera.projectionMatrix(-1.0, 1, 10), RangeError);
    EXPECT_THROW(camera.projectionMatrix(1.0, 10, 10), RangeError);
    EXPECT_THROW(camera.projectionMatrix(1.0, 10, 1), RangeError);
    EXPECT_THROW(camera.projectionMatrix(1.0, 0, 10), RangeError); // perspective needs near > 0
    EXPECT_THROW(camera.projectionMatrix(1.0, -1, 10), RangeError);
    camera.projection = Projection::Orthographic;
    EXPECT_NO_THROW(camera.projectionMatrix(1.0, -1, 10));
    EXPECT_THROW(camera.projectionMatrix(1.0, 1, std::numeric_limits<double>::infinity()), RangeError);
}

TEST(Camera, FrameKeepsTheDirection) {
    Camera camera;
    camera.eye = {3, 4, 5};
    camera.centre = {1, 1, 1};
    camera.up = {0, 1, 0};
    const glm::dvec3 dir = camera.viewDirection();
    camera.frame(box({100, 100, 100}, {102, 102, 102}));
    expectNear(camera.viewDirection(), dir, 1e-12);
    expectNear(camera.centre, {101, 101, 101}, 1e-12);
    EXPECT_NEAR(camera.parallelScale, std::sqrt(3.0), 1e-12);
}

// Issue 19, bug 5: a picture narrower than high frames the data by its width as well: every corner of the box
// projects inside the picture, for the isometric and the axis views, both projections; a wide picture frames as
// a square one (the height limits).
TEST(Camera, NarrowPicturesFrameTheWholeBox) {
    const Bounds box{{-1.0, -2.0, 0.0}, {3.0, 1.0, 0.5}};
    for (Projection projection : {Projection::Perspective, Projection::Orthographic})
        for (double aspect : {0.4, 0.75, 1.0, 2.5}) {
            const std::vector<Camera> cameras = {Camera::isometric(box, projection, 30.0, aspect),
                                                 Camera::axisView(box, ViewAxis::PlusX, projection, 30.0, aspect),
                                                 Camera::axisView(box, ViewAxis::MinusZ, projection, 30.0, aspect)};
            for (const Camera& camera : cameras) {
                const NearFar depth = camera.nearFar(box);
                const glm::dmat4 m = camera.projectionMatrix(aspect, depth.nearDistance, depth.farDistance) *
                                     camera.viewMatrix();
                for (int i = 0; i < 8; ++i) {
                    const glm::dvec4 p = m * glm::dvec4((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                                                        (i & 4) ? box.max.z : box.min.z, 1.0);
                    EXPECT_LE(std::abs(p.x / p.w), 1.0 + 1e-9) << "aspect " << aspect;
                    EXPECT_LE(std::abs(p.y / p.w), 1.0 + 1e-9) << "aspect " << aspect;
                }
            }
            // Wide pictures: as a square one.
            if (aspect >= 1.0)
                EXPECT_EQ(Camera::isometric(box, projection, 30.0, aspect).eye, Camera::isometric(box, projection).eye);
        }
}

} // namespace
} // namespace slabcast
