// SPDX-License-Identifier: BSD-3-Clause
#include "data/field_stats.h"

#include <algorithm>
#include <cmath>

namespace slabcast {

namespace {

int binOf(double v, double lo, double hi, int bins) {
    if (!(hi > lo)) return 0;
    const int b = static_cast<int>((v - lo) / (hi - lo) * bins);
    return std::clamp(b, 0, bins - 1);
}

} // namespace

FieldStats computeFieldStats(std::span<const float> values) {
    FieldStats s;
    s.count = values.size();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, minPos = lo;
    double sum = 0.0;
    for (float f : values) {
        if (std::isnan(f)) {
            ++s.nanCount;
            continue;
        }
        if (std::isinf(f)) {
            ++s.infCount;
            continue;
        }
        const double v = f;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        if (v > 0.0) minPos = std::min(minPos, v);
        sum += v;
    }
    s.linearHistogram.assign(FieldStats::kBins, 0);
    s.logHistogram.assign(FieldStats::kBins, 0);
    if (s.finiteCount() == 0) return s;
    s.min = lo;
    s.max = hi;
    s.mean = sum / static_cast<double>(s.finiteCount());
    if (std::isfinite(minPos)) s.minPositive = minPos;

    const double logLo = std::isfinite(minPos) ? std::log10(minPos) : 0.0;
    const double logHi = std::isfinite(minPos) ? std::log10(hi) : 0.0;
    for (float f : values) {
        if (!std::isfinite(f)) continue;
        ++s.linearHistogram[binOf(f, lo, hi, FieldStats::kBins)];
        if (f > 0.0f)
            ++s.logHistogram[binOf(std::log10(static_cast<double>(f)), logLo, logHi, FieldStats::kBins)];
        else
            ++s.nonPositiveCount;
    }
    return s;
}

} // namespace slabcast
