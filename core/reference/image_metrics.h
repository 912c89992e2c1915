// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "render/image.h"

#include <cstdint>
#include <vector>

namespace slabcast {

/// Differences between two images of the same size, over premultiplied linear RGBA.
struct ImageDifference {
    std::size_t pixels = 0; ///< pixels compared (the mask's ones, or all)
    double rmse = 0.0;      ///< sqrt(mean over pixels and the 4 channels of the squared difference)
    double maxError = 0.0;  ///< largest absolute channel difference
};

/// RMSE and max error over all four channels of the pixels whose mask byte is non-zero (every pixel when
/// `mask` is empty). Throws RangeError when the sizes differ or the mask size is neither 0 nor the pixel
/// count. No pixel selected: zeros.
ImageDifference compareImages(const ImageRgba& a, const ImageRgba& b, const std::vector<std::uint8_t>& mask = {});

/// Peak signal-to-noise ratio in dB, 20 log10(peak / rmse): +infinity for rmse == 0. Throws RangeError for a
/// peak that is not > 0 or a negative or NaN rmse.
double psnr(double rmse, double peak = 1.0);

/// Mean SSIM (Wang et al. 2004) on the luminance Y = 0.2126 R + 0.7152 G + 0.0722 B of the premultiplied
/// colours: an 11 x 11 Gaussian window of sigma 1.5, C1 = (0.01 L)^2, C2 = (0.03 L)^2 with dynamic range L
/// (`peak`), windows centred on every pixel whose whole window lies inside the image (the whole image as
/// one window when it is smaller than 11 pixels on a side). With a mask, the mean is over the windows
/// centred on masked pixels. 1 for identical images. Throws RangeError as compareImages() or for a peak
/// that is not > 0.
double ssimLuminance(const ImageRgba& a, const ImageRgba& b, const std::vector<std::uint8_t>& mask = {},
                     double peak = 1.0);

} // namespace slabcast
