// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "data/volume.h"
#include "model/transfer_function.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace slabcast {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TransferFunction bandTf(double lo, double hi) {
    // Opacity zero except a tent on [lo, hi] of the normalized range [0, 1] over data [0, 100].
    TransferFunction tf;
    tf.colors = {{0.0, {0, 0, 1}}, {1.0, {1, 0, 0}}};
    tf.opacities = {{0.0, 0.0}, {lo, 0.0}, {0.5 * (lo + hi), 0.8}, {hi, 0.0}, {1.0, 0.0}};
    tf.rangeMin = 0.0;
    tf.rangeMax = 100.0;
    return tf;
}

TEST(TransferFunction, ValidateNamesTheProblem) {
    TransferFunction tf = TransferFunction::ramp(0, 1);
    EXPECT_NO_THROW(tf.validate());
    TransferFunction bad = tf;
    bad.opacities = {{0.5, 0.1}, {0.2, 0.3}};
    EXPECT_THROW(bad.validate(), RangeError);
    bad = tf;
    bad.colors[0].rgb.y = 1.5;
    EXPECT_THROW(bad.validate(), RangeError);
    bad = tf;
    bad.colors.clear();
    EXPECT_THROW(bad.validate(), RangeError);
    bad = tf;
    bad.unitDistance = 0.0;
    EXPECT_THROW(bad.validate(), RangeError);
    bad = tf;
    bad.scale = ScalarScale::Log;
    EXPECT_THROW(bad.validate(), RangeError); // rangeMin 0
    bad.rangeMin = 1e-3;
    EXPECT_NO_THROW(bad.validate());
    bad = tf;
    bad.rangeMin = 2.0;
    EXPECT_THROW(bad.validate(), RangeError);
    try {
        bad = tf;
        bad.opacities[1].opacity = 2.0;
        bad.validate();
        FAIL();
    } catch (const RangeError& e) {
        EXPECT_NE(std::string(e.what()).find("opacity point 1"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("[0, 1]"), std::string::npos) << e.what();
    }
}

TEST(TransferFunction, InterpolatesAndClamps) {
    const TransferFunction tf = bandTf(0.2, 0.4);
    EXPECT_DOUBLE_EQ(tf.opacityAt(0.3), 0.8);
    EXPECT_DOUBLE_EQ(tf.opacityAt(0.25), 0.4);
    EXPECT_DOUBLE_EQ(tf.opacityAt(-1.0), 0.0);
    EXPECT_DOUBLE_EQ(tf.colorAt(0.5).x, 0.5);
    EXPECT_DOUBLE_EQ(tf.normalize(25.0), 0.25);
    EXPECT_DOUBLE_EQ(tf.normalize(-5.0), 0.0);
    EXPECT_DOUBLE_EQ(tf.normalize(500.0), 1.0);
    EXPECT_TRUE(std::isnan(tf.normalize(kNaN)));

    TransferFunction step = tf;
    step.opacities = {{0.0, 0.0}, {0.5, 0.0}, {0.5, 1.0}, {1.0, 1.0}};
    EXPECT_DOUBLE_EQ(step.opacityAt(0.4999), 0.0);
    EXPECT_DOUBLE_EQ(step.opacityAt(0.5), 1.0);

    TransferFunction log = tf;
    log.scale = ScalarScale::Log;
    log.rangeMin = 1.0;
    log.rangeMax = 1000.0;
    EXPECT_NEAR(log.normalize(10.0), 1.0 / 3.0, 1e-12);
    EXPECT_DOUBLE_EQ(log.normalize(0.0), 0.0);
    EXPECT_DOUBLE_EQ(log.normalize(-3.0), 0.0);
}

TEST(SlabAlpha, DoesNotDependOnTheSlicing) {
    const double a = 0.3, unit = 2.0, length = 5.0;
    const double whole = slabAlpha(a, unit, length);
    EXPECT_NEAR(whole, 1.0 - std::exp(-a / unit * length), 1e-15);
    for (int k : {2, 7, 100}) {
        double transmittance = 1.0;
        for (int i = 0; i < k; ++i)
            transmittance *= 1.0 - slabAlpha(a, unit, length / k);
        EXPECT_NEAR(1.0 - transmittance, whole, 1e-13) << k << " slabs";
    }
    EXPECT_EQ(slabAlpha(0.0, 1.0, 3.0), 0.0);
    EXPECT_EQ(slabAlpha(0.5, 1.0, 0.0), 0.0);
    EXPECT_GT(slabAlpha(1e-9, 1.0, 1e-9), 0.0); // expm1 keeps tiny alphas
}

TEST(TransferTable, SamplesTheFunction) {
    const TransferFunction tf = bandTf(0.2, 0.4);
    const TransferTable table(tf);
    ASSERT_GE(table.size(), 1024u);
    for (double v : {0.0, 12.5, 30.0, 33.3, 77.0, 100.0}) {
        const glm::vec4 s = table.lookup(v);
        EXPECT_NEAR(s.w, tf.opacityAt(tf.normalize(v)), 2e-3) << v;
        EXPECT_NEAR(s.x, tf.colorAt(tf.normalize(v)).x, 1e-5) << v;
    }
    EXPECT_EQ(table.lookup(kNaN), glm::vec4(0.0f));
    EXPECT_EQ(table.lookup(-1e30), table.samples().front());
    EXPECT_EQ(table.lookup(1e30), table.samples().back());
}

TEST(TransferTable, NarrowFeaturesGetEnoughSamples) {
    TransferFunction tf = bandTf(0.5, 0.5004);
    const TransferTable table(tf);
    EXPECT_GE(table.size(), 8.0 / 0.0002);
    EXPECT_LE(table.size(), 65536u);
    // The spike is seen by the table.
    float peak = 0.0f;
    for (const glm::vec4& s : table.samples())
        peak = std::max(peak, s.w);
    EXPECT_GT(peak, 0.7f);
}

// The culling test against brute force: invisible(lo, hi) is true exactly when no value in [lo, hi]
// looks up a non-zero opacity (up to the one-sample widening, which may only make it false).
TEST(TransferTable, InvisibleMatchesDenseSampling) {
    const TransferFunction tf = bandTf(0.3, 0.35);
    const TransferTable table(tf);
    std::mt19937 rng(7);
    const auto uniform = [&](double a, double b) { return a + (b - a) * (double(rng()) / 4294967296.0); };
    int invisibleCount = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        double lo = uniform(-10, 110), hi = lo + uniform(0, 20) * (trial % 3 == 0 ? 0.01 : 1.0);
        bool anyVisible = false;
        for (int k = 0; k <= 400 && !anyVisible; ++k)
            anyVisible = table.lookup(lo + (hi - lo) * k / 400.0).w > 0.0f;
        const bool invisible = table.invisible(lo, hi);
        if (anyVisible) {
            EXPECT_FALSE(invisible) << lo << " " << hi;
        }
        // Far from the band (more than a few samples), the test must cull.
        const double step = 100.0 / double(table.size() - 1);
        if (hi < 30.0 - 3 * step || lo > 35.0 + 3 * step) {
            EXPECT_TRUE(invisible) << lo << " " << hi;
        }
        invisibleCount += invisible;
    }
    EXPECT_GT(invisibleCount, 1000);
    EXPECT_TRUE(table.invisible(kNaN, kNaN));
    EXPECT_FALSE(table.invisible(kNaN, 32.0));
    EXPECT_TRUE(table.invisible(kNaN, 5.0));
    EXPECT_FALSE(table.invisible(40.0, 20.0)); // either order
}

// The per-vertex form of the test agrees with invisible() on every triangle.
TEST(TransferTable, ZeroRunsAgreeWithInvisible) {
    TransferFunction tf = bandTf(0.3, 0.35);
    tf.opacities = {{0.0, 0.0}, {0.1, 0.0}, {0.12, 0.5}, {0.14, 0.0}, {0.3, 0.0},
                    {0.32, 0.9}, {0.35, 0.0}, {0.9, 0.0}, {1.0, 0.4}};
    const TransferTable table(tf);
    std::mt19937 rng(11);
    const auto uniform = [&](double a, double b) { return a + (b - a) * (double(rng()) / 4294967296.0); };
    int invisibleCount = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        double v[3];
        const double centre = uniform(-5, 105), spread = trial % 2 ? uniform(0, 1) : uniform(0, 30);
        for (double& x : v)
            x = trial % 50 == 0 ? kNaN : centre + uniform(-spread, spread);
        if (trial % 7 == 0) v[trial % 3] = kNaN;
        const double lo = std::fmin(std::fmin(v[0], v[1]), v[2]);
        const double hi = std::fmax(std::fmax(v[0], v[1]), v[2]);
        const bool expected = table.invisible(lo, hi);
        const bool split = TransferTable::sameZeroRun(table.zeroRun(v[0]), table.zeroRun(v[1]), table.zeroRun(v[2]));
        ASSERT_EQ(split, expected) << v[0] << " " << v[1] << " " << v[2];
        invisibleCount += expected;
    }
    EXPECT_GT(invisibleCount, 2000);
    EXPECT_LT(invisibleCount, 18000);
}

TEST(TransferTable, OpacityKeyIgnoresColours) {
    TransferFunction tf = bandTf(0.3, 0.35);
    const TransferTable a(tf);
    tf.colors[0].rgb = {0, 1, 0};
    const TransferTable b(tf);
    EXPECT_EQ(a.opacityKey(), b.opacityKey());
    tf.opacities[2].opacity = 0.5;
    EXPECT_NE(TransferTable(tf).opacityKey(), a.opacityKey());
    tf = bandTf(0.3, 0.35);
    tf.rangeMax = 200.0;
    EXPECT_NE(TransferTable(tf).opacityKey(), a.opacityKey());
}

TEST(TransferTable, FullyTransparentAndDegenerateRange) {
    TransferFunction tf = TransferFunction::ramp(0, 1, 0.0);
    EXPECT_TRUE(TransferTable(tf).fullyTransparent());
    EXPECT_TRUE(TransferTable(tf).invisible(-1, 2));
    tf = TransferFunction::ramp(5, 5, 1.0);
    const TransferTable single(tf);
    EXPECT_EQ(single.coordinate(5.0), 0.0);
    EXPECT_EQ(single.coordinate(1e9), 0.0);
}

Field fieldOf(std::vector<float> values) {
    Field f;
    f.name = "f";
    f.values = std::move(values);
    f.stats = computeFieldStats(f.values);
    return f;
}

// Issue 20, defect 1: a log scale by default hid every negative value of a signed field.
TEST(DefaultTransferFunction, Issue20LogOnlyForFieldsWithoutNegativeValues) {
    const Bounds box{{0, 0, 0}, {3, 4, 0}};
    const Field positive = fieldOf({1e-3f, 1.0f, 10.0f}); // 4 decades, as before: log from the smallest value
    const TransferFunction p = defaultTransferFunction(positive, box);
    EXPECT_EQ(p.scale, ScalarScale::Log);
    EXPECT_FLOAT_EQ(float(p.rangeMin), 1e-3f);
    EXPECT_FLOAT_EQ(float(p.rangeMax), 10.0f);
    EXPECT_DOUBLE_EQ(p.unitDistance, 0.5);
    EXPECT_EQ(p.name, "Slabcast default");
    EXPECT_NO_THROW(p.validate());
    // Zeros are allowed (a density with empty cells): they map to the bottom, as in the linear scale.
    EXPECT_EQ(defaultScale(fieldOf({0.0f, 1e-3f, 10.0f}).stats), ScalarScale::Log);
    // One negative value keeps the scale linear, over the whole range.
    const Field sign = fieldOf({-1e-3f, 1e-3f, 1.0f, 10.0f});
    const TransferFunction s = defaultTransferFunction(sign, box);
    EXPECT_EQ(s.scale, ScalarScale::Linear);
    EXPECT_FLOAT_EQ(float(s.rangeMin), -1e-3f);
    EXPECT_EQ(describeScale(sign.stats, s.scale), "linear (values -0.001 .. 10, negatives included)");
    // Three decades or fewer: linear.
    EXPECT_EQ(defaultScale(fieldOf({0.02f, 10.0f}).stats), ScalarScale::Linear);
    // Forced: log starts at the smallest positive value and says what falls below it; none positive throws.
    const TransferFunction forced = defaultTransferFunction(sign, box, ScalarScale::Log);
    EXPECT_EQ(forced.scale, ScalarScale::Log);
    EXPECT_FLOAT_EQ(float(forced.rangeMin), 1e-3f);
    EXPECT_NE(describeScale(sign.stats, ScalarScale::Log).find("1 values <= 0 map to the bottom"), std::string::npos);
    EXPECT_EQ(defaultTransferFunction(positive, box, ScalarScale::Linear).scale, ScalarScale::Linear);
    EXPECT_THROW(defaultTransferFunction(fieldOf({-2.0f, 0.0f}), box, ScalarScale::Log), RangeError);
    // No finite value: [0, 1], linear; an empty box: unit distance 1.
    const TransferFunction none = defaultTransferFunction(fieldOf({NAN}), Bounds{});
    EXPECT_EQ(none.scale, ScalarScale::Linear);
    EXPECT_EQ(none.rangeMin, 0.0);
    EXPECT_EQ(none.rangeMax, 1.0);
    EXPECT_EQ(none.unitDistance, 1.0);
    EXPECT_EQ(describeScale(fieldOf({0.5f, 1.0f}).stats, ScalarScale::Linear), "linear (values 0.5 .. 1, 0.301 decades)");
    EXPECT_EQ(describeScale(fieldOf({0.0f, 0.01f, 100.0f}).stats, ScalarScale::Log),
              "log (values 0 .. 100, positive from 0.01, 4 decades); 1 values <= 0 map to the bottom of the range");
}

} // namespace
} // namespace slabcast
