// SPDX-License-Identifier: BSD-3-Clause
#include "model/probe.h"

#include "data/error.h"

#include <gtest/gtest.h>

#include <glm/mat4x4.hpp>

#include <vector>

namespace slabcast {
namespace {

// Three points on the view axis at different depths and one off it, seen along -z from z = 10.
Volume column() {
    Volume v;
    const std::vector<glm::dvec3> points{{0, 0, 2}, {0, 0, 0}, {0, 0, -2}, {1.5, 0, 0}};
    v.setPositions(points);
    v.addField("value", {0.1f, 0.5f, 0.9f, 0.7f});
    v.finalize();
    return v;
}

Camera lookingDown() {
    Camera c;
    c.eye = {0, 0, 10};
    c.centre = {0, 0, 0};
    c.up = {0, 1, 0};
    return c;
}

TEST(Probe, ReadsTheFrontmostVisiblePointUnderTheCursor) {
    const Volume v = column();
    const Camera cam = lookingDown();
    // Every value visible: the frontmost of the column, at the centre of the picture.
    TransferFunction all = TransferFunction::ramp(0.0, 1.0);
    all.opacities = {{0.0, 1.0}, {1.0, 1.0}};
    const auto front = probePoint(v, 0, cam, 200, 100, {100, 50}, 3.0, all);
    ASSERT_TRUE(front);
    EXPECT_EQ(front->point, 0u);
    EXPECT_DOUBLE_EQ(front->value, double(0.1f));
    EXPECT_NEAR(front->position.z, 2.0, 1e-6);
    EXPECT_TRUE(front->visible);
    EXPECT_LT(front->pixelDistance, 1e-6);
    // Values below 0.4 transparent: the front point is seen through; the middle one is read.
    TransferFunction upper = TransferFunction::ramp(0.0, 1.0);
    upper.opacities = {{0.0, 0.0}, {0.4, 0.0}, {1.0, 1.0}};
    const auto middle = probePoint(v, 0, cam, 200, 100, {100, 50}, 3.0, upper);
    ASSERT_TRUE(middle);
    EXPECT_EQ(middle->point, 1u);
    // Nothing visible at all: still the frontmost, marked invisible.
    TransferFunction none = TransferFunction::ramp(0.0, 1.0, 0.0);
    const auto hidden = probePoint(v, 0, cam, 200, 100, {100, 50}, 3.0, none);
    ASSERT_TRUE(hidden);
    EXPECT_EQ(hidden->point, 0u);
    EXPECT_FALSE(hidden->visible);
}

TEST(Probe, OnlyPointsNearTheCursorAndInsideTheClipBox) {
    const Volume v = column();
    const Camera cam = lookingDown();
    const TransferFunction tf = TransferFunction::ramp(0.0, 1.0);
    // The off-axis point, at x = 1.5 in the plane z = 0: found where it projects, not elsewhere.
    const glm::dmat4 pv = cam.projectionMatrix(2.0, 1.0, 20.0) * cam.viewMatrix();
    const glm::dvec4 c = pv * glm::dvec4(1.5, 0, 0, 1);
    const glm::dvec2 at((c.x / c.w * 0.5 + 0.5) * 200, (0.5 - c.y / c.w * 0.5) * 100);
    const auto side = probePoint(v, 0, cam, 200, 100, at + glm::dvec2(1.0, 0.0), 3.0, tf);
    ASSERT_TRUE(side);
    EXPECT_EQ(side->point, 3u);
    EXPECT_NEAR(side->pixelDistance, 1.0, 1e-6);
    EXPECT_FALSE(probePoint(v, 0, cam, 200, 100, {150, 90}, 3.0, tf)); // empty background
    // The nearest ring that holds a point is read: 4 pixels from the off-axis point (within a quarter of the
    // radius), its point, although the column's front point (in the outer ring) is nearer to the eye.
    const glm::dvec2 near = at - glm::dvec2(4.0, 0.0);
    ASSERT_GT(near.x - 100.0, 20.0); // the column is in the outer ring
    const auto ring = probePoint(v, 0, cam, 200, 100, near, 40.0, tf);
    ASSERT_TRUE(ring);
    EXPECT_EQ(ring->point, 3u);
    // With only the outer ring holding points (the column, 24 pixels and more away), its frontmost is read.
    const auto outer = probePoint(v, 0, cam, 200, 100, {100, 50 + 24}, 40.0, tf);
    ASSERT_TRUE(outer);
    EXPECT_EQ(outer->point, 0u);
    // A clip box that drops the front point: the next one is read.
    const Bounds clip{{-1, -1, -3}, {1, 1, 1}};
    const auto clipped = probePoint(v, 0, cam, 200, 100, {100, 50}, 3.0, tf, clip);
    ASSERT_TRUE(clipped);
    EXPECT_EQ(clipped->point, 1u);
    EXPECT_THROW(probePoint(v, 1, cam, 200, 100, {100, 50}, 3.0, tf), RangeError);
    EXPECT_THROW(probePoint(v, 0, cam, 0, 100, {100, 50}, 3.0, tf), RangeError);
}

TEST(Probe, PointsBehindTheEyeAreNotRead) {
    const Volume v = column();
    Camera inside = lookingDown();
    inside.eye = {0, 0, 1}; // between the front point (z = 2, behind) and the middle one
    const TransferFunction tf = TransferFunction::ramp(0.0, 1.0);
    const auto r = probePoint(v, 0, inside, 200, 100, {100, 50}, 3.0, tf);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->point, 1u);
}

} // namespace
} // namespace slabcast
