// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ostream>
#include <span>
#include <string>

namespace slabcast::cli {

/// Exit codes of slabcast-cli.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1; ///< an internal error (a bug)
inline constexpr int kExitBadInput = 2; ///< bad input file, bad option or unusable output path

/// Runs `slabcast-cli ARGS...` (args[0] is the command, e.g. "info"), writing results to `out` and
/// messages to `err`. Never throws; returns the exit code.
int run(std::span<const std::string> args, std::ostream& out, std::ostream& err);

} // namespace slabcast::cli
