// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace slabcast {

/// Statistics of one scalar field. Ranges and histograms ignore NaN and Inf values.
struct FieldStats {
    std::size_t count = 0;    ///< all values
    std::size_t nanCount = 0; ///< NaN values
    std::size_t infCount = 0; ///< +Inf or -Inf values
    double min = std::numeric_limits<double>::quiet_NaN(); ///< over finite values; NaN when there are none
    double max = std::numeric_limits<double>::quiet_NaN();
    double minPositive = std::numeric_limits<double>::quiet_NaN(); ///< smallest finite value > 0 (log scales)
    double mean = std::numeric_limits<double>::quiet_NaN();

    /// `kBins` equal bins over [min, max].
    std::vector<std::uint64_t> linearHistogram;
    /// `kBins` equal bins of log10 over [log10 minPositive, log10 max]; values <= 0 are counted in
    /// `nonPositiveCount` instead.
    std::vector<std::uint64_t> logHistogram;
    std::size_t nonPositiveCount = 0;

    std::size_t finiteCount() const { return count - nanCount - infCount; }
    /// True when the finite values do not vary (one value, or none): such a field draws nothing with a
    /// default transfer function.
    bool isConstant() const { return !(max > min); }
    static constexpr int kBins = 256;
};

/// Computes the statistics of a field's values in one pass over the data for the range and one for the
/// histograms.
FieldStats computeFieldStats(std::span<const float> values);

} // namespace slabcast
