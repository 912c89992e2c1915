// SPDX-License-Identifier: BSD-3-Clause
#include "model/scale_ticks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace slabcast {
namespace {

std::vector<double> values(const ScaleTicks& s, bool labelledOnly = false) {
    std::vector<double> v;
    for (const ScaleTick& t : s.ticks)
        if (!labelledOnly || t.labelled) v.push_back(t.value);
    return v;
}

TEST(ScaleTicks, LinearTicksAreNiceMultiplesInsideTheRange) {
    // fire_ug's temperature: 298..692 K.
    const ScaleTicks s = scaleTicks(298.0, 692.0, ScalarScale::Linear, 6);
    EXPECT_EQ(values(s), (std::vector<double>{300, 400, 500, 600}));
    EXPECT_EQ(s.decimals, 0);
    EXPECT_FALSE(s.scientific);
    EXPECT_NEAR(s.ticks.front().t, (300.0 - 298.0) / 394.0, 1e-12);
    EXPECT_NEAR(s.ticks.back().t, (600.0 - 298.0) / 394.0, 1e-12);
    // post's pressure 0.355..1.64: step 0.25 (0.2 would give seven labels), two decimals.
    const ScaleTicks p = scaleTicks(0.355, 1.64, ScalarScale::Linear, 6);
    EXPECT_EQ(p.decimals, 2);
    ASSERT_EQ(p.ticks.size(), 5u);
    EXPECT_NEAR(p.ticks.front().value, 0.5, 1e-12);
    EXPECT_NEAR(p.ticks.back().value, 1.5, 1e-12);
    EXPECT_EQ(scaleTicks(0.355, 1.64, ScalarScale::Linear, 7).decimals, 1); // step 0.2
    // A signed range keeps an exact zero.
    const ScaleTicks z = scaleTicks(-3.0, 1.0, ScalarScale::Linear, 5);
    EXPECT_EQ(values(z), (std::vector<double>{-3, -2, -1, 0, 1}));
    EXPECT_FALSE(std::signbit(z.ticks[3].value));
    // Either order; never more labels than asked.
    EXPECT_EQ(values(scaleTicks(692.0, 298.0, ScalarScale::Linear, 6)), values(s));
    for (int n = 2; n <= 10; ++n) EXPECT_LE(int(scaleTicks(0.0, 7.3, ScalarScale::Linear, n).ticks.size()), n) << n;
}

TEST(ScaleTicks, HugeOrTinyLinearValuesAreScientific) {
    const ScaleTicks big = scaleTicks(0.0, 2.5e6, ScalarScale::Linear, 6);
    EXPECT_TRUE(big.scientific);
    EXPECT_EQ(values(big), (std::vector<double>{0, 5e5, 1e6, 1.5e6, 2e6, 2.5e6}));
    EXPECT_EQ(big.decimals, 1); // 1.5 x 10^6
    const ScaleTicks tiny = scaleTicks(1e-5, 5e-5, ScalarScale::Linear, 5);
    EXPECT_TRUE(tiny.scientific);
    EXPECT_EQ(tiny.decimals, 0); // 1, 2, 3, 4, 5 x 10^-5
    EXPECT_EQ(tiny.ticks.size(), 5u);
}

TEST(ScaleTicks, LogTicksArePowersOfTen) {
    // Enzo's density: 6e-28 .. 1.6e-21 g/cm^3, seven powers of ten inside.
    const ScaleTicks s = scaleTicks(6e-28, 1.6e-21, ScalarScale::Log, 6);
    EXPECT_TRUE(s.scientific);
    ASSERT_EQ(s.ticks.size(), 7u);
    for (std::size_t i = 0; i < s.ticks.size(); ++i)
        EXPECT_NEAR(std::log10(s.ticks[i].value), -27.0 + double(i), 1e-9);
    // Seven decades, six labels at most: every second one labelled, the others minor.
    EXPECT_EQ(values(s, true).size(), 4u);
    EXPECT_TRUE(s.ticks[0].labelled);
    EXPECT_FALSE(s.ticks[1].labelled);
    // Positions on the log scale.
    const double span = std::log10(1.6e-21) - std::log10(6e-28);
    EXPECT_NEAR(s.ticks[0].t, (-27.0 - std::log10(6e-28)) / span, 1e-9);
    // Two decades: 1, 2, 5 times the powers of ten.
    const ScaleTicks few = scaleTicks(1.0, 100.0, ScalarScale::Log, 8);
    EXPECT_EQ(values(few, true), (std::vector<double>{1, 2, 5, 10, 20, 50, 100}));
    // Within one decade and no power of ten inside: 2 and 5 (or the linear ticks, placed on the log scale).
    const ScaleTicks narrow = scaleTicks(1.5, 8.0, ScalarScale::Log, 6);
    EXPECT_EQ(values(narrow), (std::vector<double>{2, 5}));
    const ScaleTicks linearOnLog = scaleTicks(2.1, 4.9, ScalarScale::Log, 6);
    ASSERT_GE(linearOnLog.ticks.size(), 2u);
    EXPECT_NEAR(linearOnLog.ticks.front().t, (std::log10(2.5) - std::log10(2.1)) / (std::log10(4.9) - std::log10(2.1)),
                1e-9);
}

TEST(ScaleTicks, DegenerateRanges) {
    EXPECT_TRUE(scaleTicks(0.0, 10.0, ScalarScale::Log).ticks.empty()); // log needs lo > 0
    EXPECT_TRUE(scaleTicks(-1.0, 10.0, ScalarScale::Log).ticks.empty());
    EXPECT_TRUE(scaleTicks(0.0, INFINITY, ScalarScale::Linear).ticks.empty());
    EXPECT_TRUE(scaleTicks(NAN, 1.0, ScalarScale::Linear).ticks.empty());
    const ScaleTicks one = scaleTicks(7.0, 7.0, ScalarScale::Linear);
    ASSERT_EQ(one.ticks.size(), 1u);
    EXPECT_EQ(one.ticks[0].value, 7.0);
}

} // namespace
} // namespace slabcast
