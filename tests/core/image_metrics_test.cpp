// SPDX-License-Identifier: BSD-3-Clause
#include "reference/image_metrics.h"

#include "data/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace slabcast {
namespace {

// A seeded image with values in [0, 0.8], structure at several scales.
ImageRgba noiseImage(int w, int h, std::uint32_t seed) {
    std::mt19937 rng(seed);
    ImageRgba image(w, h);
    for (int row = 0; row < h; ++row)
        for (int col = 0; col < w; ++col) {
            const float u = float(rng()) / 4294967296.0f;
            const float smooth = 0.4f + 0.3f * std::sin(0.3f * float(col)) * std::cos(0.2f * float(row));
            image.at(col, row) = glm::vec4(0.5f * smooth + 0.1f * u, smooth, 0.2f * u + 0.3f, 0.8f * smooth);
        }
    return image;
}

TEST(ImageMetrics, IdenticalImagesHaveZeroErrorInfinitePsnrAndSsimOne) {
    const ImageRgba a = noiseImage(40, 30, 1);
    const ImageDifference d = compareImages(a, a);
    EXPECT_EQ(d.pixels, 1200u);
    EXPECT_EQ(d.rmse, 0.0);
    EXPECT_EQ(d.maxError, 0.0);
    EXPECT_EQ(psnr(d.rmse), std::numeric_limits<double>::infinity());
    EXPECT_NEAR(ssimLuminance(a, a), 1.0, 1e-12);
}

TEST(ImageMetrics, ConstantOffsetGivesRmseAndMaxEqualToTheOffset) {
    const ImageRgba a = noiseImage(33, 21, 2);
    ImageRgba b = a;
    for (auto& p : b.pixels()) p += glm::vec4(0.125f); // exact in float
    const ImageDifference d = compareImages(a, b);
    EXPECT_NEAR(d.rmse, 0.125, 1e-7);
    EXPECT_NEAR(d.maxError, 0.125, 1e-7);
    EXPECT_NEAR(psnr(d.rmse), 20.0 * std::log10(8.0), 1e-5);
    EXPECT_NEAR(psnr(d.rmse, 255.0), 20.0 * std::log10(255.0 * 8.0), 1e-5);
    // A luminance offset keeps the structure: SSIM below 1 only through the luminance term.
    const double s = ssimLuminance(a, b);
    EXPECT_LT(s, 1.0);
    EXPECT_GT(s, 0.8);
}

TEST(ImageMetrics, OneChannelOfOnePixelOff) {
    const ImageRgba a(10, 10, glm::vec4(0.5f));
    ImageRgba b = a;
    b.at(3, 4).y = 1.5f; // error 1 in one of 400 channel values
    const ImageDifference d = compareImages(a, b);
    EXPECT_NEAR(d.rmse, std::sqrt(1.0 / 400.0), 1e-12);
    EXPECT_EQ(d.maxError, 1.0);
    // Masked out: no difference left; masked alone: rmse over its 4 channels.
    std::vector<std::uint8_t> mask(100, 1);
    mask[4 * 10 + 3] = 0;
    EXPECT_EQ(compareImages(a, b, mask).rmse, 0.0);
    EXPECT_EQ(compareImages(a, b, mask).pixels, 99u);
    std::vector<std::uint8_t> only(100, 0);
    only[4 * 10 + 3] = 1;
    EXPECT_NEAR(compareImages(a, b, only).rmse, 0.5, 1e-12);
    EXPECT_EQ(compareImages(a, b, std::vector<std::uint8_t>(100, 0)).pixels, 0u);
}

TEST(ImageMetrics, SsimFallsWithNoiseAndStructureLoss) {
    const ImageRgba a = noiseImage(64, 48, 3);
    ImageRgba small = a, large = a;
    std::mt19937 rng(9);
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        const float n = (float(rng()) / 4294967296.0f - 0.5f);
        small.pixels()[i] += glm::vec4(0.02f * n, 0.02f * n, 0.02f * n, 0.0f);
        large.pixels()[i] += glm::vec4(0.3f * n, 0.3f * n, 0.3f * n, 0.0f);
    }
    const double ss = ssimLuminance(a, small), sl = ssimLuminance(a, large);
    EXPECT_LT(ss, 1.0);
    EXPECT_GT(ss, sl);
    EXPECT_LT(sl, 0.7);
    // Alpha does not enter SSIM (luminance of rgb only).
    ImageRgba alphaOnly = a;
    for (auto& p : alphaOnly.pixels()) p.w = 0.0f;
    EXPECT_NEAR(ssimLuminance(a, alphaOnly), 1.0, 1e-12);
    // An inverted image is anti-correlated: SSIM negative.
    ImageRgba inverted = a;
    for (auto& p : inverted.pixels()) p = glm::vec4(glm::vec3(1.0f) - glm::vec3(p), p.w);
    EXPECT_LT(ssimLuminance(a, inverted), 0.0);
    // A mask restricts the windows: the noise only in the left half is not seen from the right.
    ImageRgba leftNoise = a;
    for (int row = 0; row < 48; ++row)
        for (int col = 0; col < 20; ++col) leftNoise.at(col, row) = large.at(col, row);
    std::vector<std::uint8_t> right(a.pixelCount(), 0);
    for (int row = 0; row < 48; ++row)
        for (int col = 32; col < 64; ++col) right[std::size_t(row) * 64 + std::size_t(col)] = 1;
    EXPECT_NEAR(ssimLuminance(a, leftNoise, right), 1.0, 1e-12);
    EXPECT_LT(ssimLuminance(a, leftNoise), 0.95);
}

TEST(ImageMetrics, TinyImagesUseOneWindow) {
    const ImageRgba a = noiseImage(5, 4, 4);
    EXPECT_NEAR(ssimLuminance(a, a), 1.0, 1e-12);
    ImageRgba b = a;
    b.at(1, 1).x += 0.5f;
    EXPECT_LT(ssimLuminance(a, b), 1.0);
}

TEST(ImageMetrics, InvalidArgumentsThrow) {
    const ImageRgba a(4, 4), b(4, 5);
    EXPECT_THROW(compareImages(a, b), RangeError);
    EXPECT_THROW(ssimLuminance(a, b), RangeError);
    EXPECT_THROW(compareImages(a, a, std::vector<std::uint8_t>(3, 1)), RangeError);
    EXPECT_THROW(psnr(0.1, 0.0), RangeError);
    EXPECT_THROW(psnr(-1.0), RangeError);
    EXPECT_THROW(psnr(std::numeric_limits<double>::quiet_NaN()), RangeError);
    EXPECT_THROW(ssimLuminance(a, a, {}, -1.0), RangeError);
}

} // namespace
} // namespace slabcast
