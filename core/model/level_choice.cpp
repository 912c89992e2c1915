// SPDX-License-Identifier: BSD-3-Clause
#include "model/level_choice.h"

#include "data/error.h"

#include <cmath>
#include <string>

namespace slabcast {

int chooseAutoLevel(const std::vector<double>& seconds, const std::vector<std::size_t>& points,
                    double budgetSeconds) {
    if (seconds.size() != points.size())
        throw RangeError("chooseAutoLevel: " + std::to_string(seconds.size()) + " times for " +
                         std::to_string(points.size()) + " levels");
    const int n = int(seconds.size());
    if (n == 0) return -1;
    auto known = [&](int i) { return std::isfinite(seconds[std::size_t(i)]) && seconds[std::size_t(i)] >= 0.0; };
    auto estimate = [&](int i) -> double {
        if (known(i)) return seconds[std::size_t(i)];
        for (int d = 1; d < n; ++d) {
            for (int j : {i + d, i - d}) { // a coarser level's time first: its estimate errs on the safe side
                if (j < 0 || j >= n || !known(j) || points[std::size_t(j)] == 0) continue;
                return seconds[std::size_t(j)] * double(points[std::size_t(i)]) / double(points[std::size_t(j)]);
            }
        }
        return std::nan("");
    };
    for (int i = 0; i < n; ++i) {
        const double t = estimate(i);
        if (std::isfinite(t) && t <= budgetSeconds) return i;
    }
    return n - 1;
}

} // namespace slabcast
