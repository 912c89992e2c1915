// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstddef>
#include <vector>

namespace slabcast {

/// The level Auto draws while the user navigates: the finest level whose frame fits `budgetSeconds`.
/// `seconds[i]` is the last measured frame time of level i (0 = finest), NaN or negative when unknown;
/// `points[i]` its point count (same length). An unknown time is estimated from the nearest level with a
/// known time, scaled by the point ratio (frame time grows about linearly with points). With no time known
/// at all the coarsest level is chosen; when no level fits, the coarsest. Returns -1 for no levels.
/// Throws RangeError when the vectors differ in length.
int chooseAutoLevel(const std::vector<double>& seconds, const std::vector<std::size_t>& points,
                    double budgetSeconds);

} // namespace slabcast
