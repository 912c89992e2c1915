// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <cstring>

namespace slabcast {

/// exp(x) - 1 in float, inline and branch-free, for the compositors' opacity correction (alpha = -expm1(-x)):
/// libm's expm1f is a call the compiler cannot inline or vectorize, and was a fifth of the per-fragment CPU
/// compositor's time. Accuracy over every finite float x (tests/core/fast_exp_test.cpp checks it against
/// double std::expm1 at 2^24 points spread over the whole range, and at the edges): relative error at most
/// 2.5e-7 (about 2 ulp), and the tiny-x behaviour of expm1 (fastExpm1(x) = x for |x| < 2^-25), so
/// 1 - exp(-x) keeps its digits where alpha is small. x below -17.4 gives -1 (as expm1f rounds it); x above
/// 88.7228 (where expm1f overflows) gives +inf; NaN gives NaN.
///
/// Method: x = k ln 2 + r with |r| <= ln 2 / 2 (Cody-Waite, two-part ln 2, exact for |k| <= 128), a degree-7
/// Taylor polynomial for expm1(r) (truncation below 1.5e-8 relative), then expm1(x) = 2^k expm1(r) + (2^k - 1),
/// where both the scaling and 2^k - 1 are exact for the k that matter, so the sum rounds once.
inline float fastExpm1(float x) {
    // Clamped so that 2^k stays a normal float for k in [-126, 127] (k = 128 only at the very top, handled by
    // `extra`); below -87 the result rounds to -1 anyway. NaN is replaced by 0 here (no float-to-int
    // conversion of a NaN) and restored at the end.
    const float xc = x != x ? 0.0f : (x < -87.0f ? -87.0f : (x > 88.72283935546875f ? 88.72283935546875f : x));
    // Round to nearest without a libm call: adding 1.5 * 2^23 leaves no fraction bits (|x log2 e| < 2^22).
    const float kf = (xc * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
    const float r = (xc - kf * 0.693145751953125f) - kf * 1.428606820309417232e-06f;
    // expm1(r) = r + r^2 (1/2 + r (1/6 + r (1/24 + r (1/120 + r (1/720 + r / 5040)))))
    float p = 1.98412698412698413e-4f;
    p = p * r + 1.38888888888888889e-3f;
    p = p * r + 8.33333333333333333e-3f;
    p = p * r + 4.16666666666666667e-2f;
    p = p * r + 1.66666666666666667e-1f;
    p = p * r + 0.5f;
    const float em1 = r + (r * r) * p;
    // 2^k = scale * 2^extra with scale = 2^min(k, 127): 2^128 (em1 + 1) - 1 = scale (2 em1 + 1) + scale - 1.
    const float kLow = kf < 127.0f ? kf : 127.0f;
    const float extra = kf - kLow; // 0, or 1 when k = 128
    const std::uint32_t bits = std::uint32_t(int(kLow) + 127) << 23;
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    // k = 0: scale = 1 and the sum is em1 itself, exactly (tiny x: em1 = r = x).
    float result = scale * (em1 * (1.0f + extra) + extra) + (scale - 1.0f);
    if (x > 88.72283935546875f) result = __builtin_inff();
    if (x != x) result = x;
    return result;
}

/// The opacity of a slab of optical depth x >= 0: 1 - exp(-x) = -expm1(-x), with fastExpm1's accuracy.
inline float opacityOfDepth(float x) { return -fastExpm1(-x); }

} // namespace slabcast
