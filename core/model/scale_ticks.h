// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/transfer_function.h"

#include <vector>

namespace slabcast {

/// One tick of a colour legend or a value axis.
struct ScaleTick {
    double value = 0.0;    ///< data value
    double t = 0.0;        ///< its position in [0, 1] along the range, as TransferFunction::normalize maps it
    bool labelled = true;  ///< false: a minor tick, drawn without a label
};

/// Ticks over a value range, with what their labels need to be told apart.
struct ScaleTicks {
    std::vector<ScaleTick> ticks; ///< ascending
    /// Labels in fixed notation with this many digits after the decimal point (linear scales whose values
    /// and step are neither huge nor tiny).
    int decimals = 0;
    /// Labels as mantissa and power of ten (log scales, and linear ranges beyond 10^5 or with a step below
    /// 10^-3); `decimals` is then the mantissa's.
    bool scientific = false;
};

/// Ticks for the range [lo, hi] (either order; equal bounds give one tick) on `scale`, at most `maxLabels`
/// labelled (at least 2):
///  - linear: multiples of a "nice" step (1, 2 or 5 times a power of ten) inside the range;
///  - log (lo > 0): the powers of ten inside the range, every k-th labelled when there are too many and the
///    others minor; within less than two decades also 2 and 5 times the powers of ten; with fewer than two
///    labels that way, the linear ticks, placed on the log scale.
/// Non-finite bounds, or a log scale with lo <= 0, give no ticks.
ScaleTicks scaleTicks(double lo, double hi, ScalarScale scale, int maxLabels = 6);

} // namespace slabcast
