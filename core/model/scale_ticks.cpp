// SPDX-License-Identifier: BSD-3-Clause
#include "model/scale_ticks.h"

#include <algorithm>
#include <cmath>

namespace slabcast {

namespace {

double positionOf(double value, double lo, double hi, ScalarScale scale) {
    if (hi <= lo) return 0.0;
    const double t = scale == ScalarScale::Log ? (std::log10(value) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                                               : (value - lo) / (hi - lo);
    return std::clamp(t, 0.0, 1.0);
}

/// Ticks of `step` inside [lo, hi].
double tickCount(double lo, double hi, double step) {
    return std::floor(hi / step + 1e-9) - std::ceil(lo / step - 1e-9) + 1.0;
}

/// The smallest step of the form {1, 2, 2.5, 5} x 10^k that gives at most `maxLabels` ticks in [lo, hi].
double niceStep(double lo, double hi, int maxLabels) {
    const double raw = (hi - lo) / std::max(1, maxLabels);
    double power = std::pow(10.0, std::floor(std::log10(raw)));
    for (;; power *= 10.0)
        for (double m : {1.0, 2.0, 2.5, 5.0})
            if (tickCount(lo, hi, m * power) <= maxLabels) return m * power;
}

ScaleTicks linearTicks(double lo, double hi, ScalarScale placement, int maxLabels) {
    ScaleTicks out;
    const double step = niceStep(lo, hi, maxLabels);
    const double first = std::ceil(lo / step - 1e-9);
    const double last = std::floor(hi / step + 1e-9);
    for (double k = first; k <= last; k += 1.0) {
        double value = k * step;
        if (std::abs(value) < step * 1e-9) value = 0.0; // no "-0" from rounding
        out.ticks.push_back({value, positionOf(std::clamp(value, lo, hi), lo, hi, placement), true});
    }
    const double largest = std::max(std::abs(lo), std::abs(hi));
    out.scientific = largest >= 1e5 || step < 1e-3;
    // Digits after the point that tell the ticks apart: the fewest that write the step exactly (0.25: 2,
    // 20: 0), for the mantissa relative to the largest value's power of ten when scientific.
    const double unit = out.scientific ? std::pow(10.0, std::floor(std::log10(largest))) : 1.0;
    for (out.decimals = 0; out.decimals < 6; ++out.decimals) {
        const double scaled = step / unit * std::pow(10.0, out.decimals);
        if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) break;
    }
    return out;
}

} // namespace

ScaleTicks scaleTicks(double lo, double hi, ScalarScale scale, int maxLabels) {
    maxLabels = std::max(2, maxLabels);
    if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
    if (lo > hi) std::swap(lo, hi);
    if (scale == ScalarScale::Log && lo <= 0.0) return {};
    if (lo == hi) {
        ScaleTicks one = linearTicks(lo - 1.0, lo + 1.0, ScalarScale::Linear, 3);
        one.ticks = {{lo, 0.0, true}};
        one.scientific = scale == ScalarScale::Log || one.scientific;
        return one;
    }
    if (scale == ScalarScale::Linear) return linearTicks(lo, hi, ScalarScale::Linear, maxLabels);

    ScaleTicks out;
    out.scientific = true;
    const int firstDecade = int(std::ceil(std::log10(lo) - 1e-9));
    const int lastDecade = int(std::floor(std::log10(hi) + 1e-9));
    const int decades = lastDecade - firstDecade + 1;
    if (decades >= 2) {
        const int every = (decades + maxLabels - 1) / maxLabels; // label every k-th power of ten
        for (int e = firstDecade; e <= lastDecade; ++e) {
            const double value = std::pow(10.0, e);
            out.ticks.push_back({value, positionOf(value, lo, hi, scale), (e - firstDecade) % every == 0});
        }
        if (std::log10(hi / lo) < 2.5) { // few decades: 2 and 5 times them as well, labelled if there is room
            std::vector<ScaleTick> more;
            for (int e = firstDecade - 1; e <= lastDecade; ++e)
                for (double m : {2.0, 5.0}) {
                    const double value = m * std::pow(10.0, e);
                    if (value >= lo * (1.0 - 1e-12) && value <= hi * (1.0 + 1e-12))
                        more.push_back({value, positionOf(value, lo, hi, scale), true});
                }
            const bool room = int(out.ticks.size() + more.size()) <= maxLabels;
            for (ScaleTick& t : more) t.labelled = room;
            out.ticks.insert(out.ticks.end(), more.begin(), more.end());
            std::sort(out.ticks.begin(), out.ticks.end(),
                      [](const ScaleTick& a, const ScaleTick& b) { return a.value < b.value; });
        }
        return out;
    }
    // Less than two powers of ten inside: 1, 2 and 5 times the powers of ten, else the linear ticks.
    for (int e = firstDecade - 1; e <= lastDecade; ++e)
        for (double m : {1.0, 2.0, 5.0}) {
            const double value = m * std::pow(10.0, e);
            if (value >= lo * (1.0 - 1e-12) && value <= hi * (1.0 + 1e-12))
                out.ticks.push_back({value, positionOf(value, lo, hi, scale), true});
        }
    if (out.ticks.size() >= 2 && int(out.ticks.size()) <= maxLabels) return out;
    ScaleTicks linear = linearTicks(lo, hi, ScalarScale::Log, maxLabels);
    linear.scientific = true;
    return linear;
}

} // namespace slabcast
