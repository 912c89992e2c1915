// SPDX-License-Identifier: BSD-3-Clause
#include "reference/image_metrics.h"

#include "data/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace slabcast {
namespace {

void checkSizes(const ImageRgba& a, const ImageRgba& b, const std::vector<std::uint8_t>& mask, const char* what) {
    if (a.width() != b.width() || a.height() != b.height())
        throw RangeError(std::string(what) + ": image sizes differ (" + std::to_string(a.width()) + "x" +
                         std::to_string(a.height()) + " and " + std::to_string(b.width()) + "x" +
                         std::to_string(b.height()) + ")");
    if (!mask.empty() && mask.size() != a.pixelCount())
        throw RangeError(std::string(what) + ": mask has " + std::to_string(mask.size()) + " entries, expected 0 or " +
                         std::to_string(a.pixelCount()));
}

double luminance(const glm::vec4& p) { return 0.2126 * p.x + 0.7152 * p.y + 0.0722 * p.z; }

} // namespace

ImageDifference compareImages(const ImageRgba& a, const ImageRgba& b, const std::vector<std::uint8_t>& mask) {
    checkSizes(a, b, mask, "compareImages");
    ImageDifference d;
    double sum = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        if (!mask.empty() && !mask[i]) continue;
        ++d.pixels;
        for (int c = 0; c < 4; ++c) {
            const double e = double(a.pixels()[i][c]) - double(b.pixels()[i][c]);
            sum += e * e;
            d.maxError = std::max(d.maxError, std::abs(e));
        }
    }
    if (d.pixels > 0) d.rmse = std::sqrt(sum / (4.0 * double(d.pixels)));
    return d;
}

double psnr(double rmse, double peak) {
    if (!(peak > 0.0) || !std::isfinite(peak)) throw RangeError("psnr: peak " + std::to_string(peak) + " must be finite and > 0");
    if (!(rmse >= 0.0)) throw RangeError("psnr: rmse " + std::to_string(rmse) + " must be >= 0");
    if (rmse == 0.0) return std::numeric_limits<double>::infinity();
    return 20.0 * std::log10(peak / rmse);
}

double ssimLuminance(const ImageRgba& a, const ImageRgba& b, const std::vector<std::uint8_t>& mask, double peak) {
    checkSizes(a, b, mask, "ssimLuminance");
    if (!(peak > 0.0) || !std::isfinite(peak)) throw RangeError("ssimLuminance: peak " + std::to_string(peak) + " must be finite and > 0");
    const int w = a.width(), h = a.height();
    const double c1 = (0.01 * peak) * (0.01 * peak), c2 = (0.03 * peak) * (0.03 * peak);
    std::vector<double> ya(a.pixelCount()), yb(b.pixelCount());
    for (std::size_t i = 0; i < ya.size(); ++i) ya[i] = luminance(a.pixels()[i]), yb[i] = luminance(b.pixels()[i]);

    // One window's SSIM over [x0, x0 + ww) x [y0, y0 + wh) with separable weights gx, gy (normalized).
    const auto window = [&](int x0, int y0, const std::vector<double>& gx, const std::vector<double>& gy) {
        double ma = 0, mb = 0, saa = 0, sbb = 0, sab = 0;
        for (std::size_t j = 0; j < gy.size(); ++j)
            for (std::size_t i = 0; i < gx.size(); ++i) {
                const std::size_t p = (std::size_t(y0) + j) * std::size_t(w) + std::size_t(x0) + i;
                const double g = gx[i] * gy[j];
                ma += g * ya[p], mb += g * yb[p];
                saa += g * ya[p] * ya[p], sbb += g * yb[p] * yb[p], sab += g * ya[p] * yb[p];
            }
        const double va = std::max(0.0, saa - ma * ma), vb = std::max(0.0, sbb - mb * mb), cov = sab - ma * mb;
        return ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
    };
    const auto gaussian = [](int n) {
        std::vector<double> g;
        g.resize(std::size_t(n));
        double sum = 0.0;
        for (int i = 0; i < n; ++i) {
            const double x = i - (n - 1) / 2.0;
            g[std::size_t(i)] = std::exp(-x * x / (2.0 * 1.5 * 1.5));
            sum += g[std::size_t(i)];
        }
        for (double& v : g) v /= sum;
        return g;
    };
    constexpr int kWindow = 11, kHalf = 5;
    if (w < kWindow || h < kWindow) {
        // One window over the whole image, unweighted.
        if (!mask.empty() && std::none_of(mask.begin(), mask.end(), [](std::uint8_t m) { return m != 0; })) return 1.0;
        return window(0, 0, std::vector<double>(std::size_t(w), 1.0 / w), std::vector<double>(std::size_t(h), 1.0 / h));
    }
    const std::vector<double> g = gaussian(kWindow);
    double sum = 0.0;
    std::size_t count = 0;
    for (int y = kHalf; y < h - kHalf; ++y)
        for (int x = kHalf; x < w - kHalf; ++x) {
            if (!mask.empty() && !mask[std::size_t(y) * std::size_t(w) + std::size_t(x)]) continue;
            sum += window(x - kHalf, y - kHalf, g, g);
            ++count;
        }
    return count > 0 ? sum / double(count) : 1.0;
}

} // namespace slabcast
