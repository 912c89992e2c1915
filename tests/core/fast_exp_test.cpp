// SPDX-License-Identifier: BSD-3-Clause
// fastExpm1 (the compositors' opacity correction) against double-precision std::expm1 over every float range.
#include "render/fast_exp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace slabcast {
namespace {

float fromBits(std::uint32_t bits) {
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}

// The accuracy promised in fast_exp.h: relative error <= 2.5e-7 against the double result rounded to float.
constexpr double kMaxRelativeError = 2.5e-7;

void expectAccurate(float x, double& worst) {
    const double exact = std::expm1(double(x));
    const float got = fastExpm1(x);
    if (exact > double(std::numeric_limits<float>::max())) {
        ASSERT_TRUE(std::isinf(got) && got > 0.0f) << "x = " << x;
        return;
    }
    ASSERT_TRUE(std::isfinite(got)) << "x = " << x;
    const double relative = exact == 0.0 ? std::abs(double(got)) : std::abs(double(got) - exact) / std::abs(exact);
    worst = std::max(worst, relative);
    ASSERT_LE(relative, kMaxRelativeError) << "x = " << x << ": " << got << " against " << exact;
}

TEST(FastExpm1, MatchesStdExpm1OverEveryFiniteFloat) {
    // 2^24 float bit patterns, evenly spread over all 2^32 (both signs, every exponent), plus their neighbours
    // of the last bits through the odd stride.
    double worst = 0.0;
    for (std::uint64_t bits = 0; bits < (std::uint64_t{1} << 32); bits += 255) {
        const float x = fromBits(std::uint32_t(bits));
        if (!std::isfinite(x)) continue;
        expectAccurate(x, worst);
        if (HasFatalFailure()) return;
    }
    RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(FastExpm1, DenseOverTheOpacityRange) {
    // The compositors call it with -x, x = optical depth of one slab in [0, 100]: every 1e-4 there, where
    // alpha goes from 0 to 1 - 4e-44, and around the reduction's switch points k ln 2 / 2.
    double worst = 0.0;
    for (int i = 0; i <= 1'000'000; ++i) expectAccurate(-float(i) * 1e-4f, worst);
    for (int k = -60; k <= 60; ++k)
        for (int j = -64; j <= 64; ++j) expectAccurate(std::nextafter(float(k) * 0.34657359f, 0.0f) + float(j) * 1e-7f, worst);
    EXPECT_LE(worst, kMaxRelativeError);
}

TEST(FastExpm1, EdgesOfTheRange) {
    EXPECT_EQ(fastExpm1(0.0f), 0.0f);
    // Tiny x: expm1(x) = x, so that 1 - exp(-x) keeps the digits of a faint slab.
    for (float x : {1e-30f, -1e-30f, 1e-10f, -3e-8f, std::numeric_limits<float>::denorm_min(),
                    std::numeric_limits<float>::min()})
        EXPECT_EQ(fastExpm1(x), x) << x;
    EXPECT_EQ(fastExpm1(-88.0f), -1.0f);
    EXPECT_EQ(fastExpm1(-1e30f), -1.0f);
    EXPECT_EQ(fastExpm1(-std::numeric_limits<float>::infinity()), -1.0f);
    EXPECT_TRUE(std::isinf(fastExpm1(88.73f)));
    EXPECT_TRUE(std::isinf(fastExpm1(std::numeric_limits<float>::infinity())));
    EXPECT_FLOAT_EQ(fastExpm1(88.72f), float(std::expm1(double(88.72f))));
    EXPECT_TRUE(std::isnan(fastExpm1(std::numeric_limits<float>::quiet_NaN())));
    EXPECT_EQ(opacityOfDepth(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(opacityOfDepth(1.0f), float(-std::expm1(-1.0)));
}

} // namespace
} // namespace slabcast
