// SPDX-License-Identifier: BSD-3-Clause
// Small helpers shared by the benchmark programs.
#pragma once

#include "data/volume.h"
#include "model/transfer_function.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace slabcast::bench {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

/// "10000,100000" -> {10000, 100000}.
inline std::vector<std::size_t> parseList(const char* s) {
    std::vector<std::size_t> out;
    std::stringstream in(s);
    std::string item;
    while (std::getline(in, item, ','))
        out.push_back(std::stoul(item));
    return out;
}

/// The accuracy benchmarks' transfer function for a volume's first field: a full-opacity ramp over its range
/// (log scale when the positive values span more than three decades), unit distance a tenth of the diagonal.
inline TransferFunction accuracyTransferFunction(const Volume& volume) {
    const FieldStats& st = volume.fields[0].stats;
    TransferFunction tf = TransferFunction::ramp(st.min, st.max, 1.0);
    if (st.minPositive > 0 && st.max > 1000 * st.minPositive) {
        tf.scale = ScalarScale::Log;
        tf.rangeMin = st.minPositive;
    }
    tf.unitDistance = volume.bounds().diagonal() / 10.0;
    return tf;
}

} // namespace slabcast::bench
