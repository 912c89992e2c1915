// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ostream>
#include <span>
#include <string>

namespace slabcast::cli {

/// `slabcast-cli bench-accuracy DATA [--views K] [--size WxH] [--levels all|N] [--field F] [--tf PRESET.json]
/// [-o PREFIX] ...`: run time against error. For K views renders the exact reference once, then every
/// hierarchy level through FramePipeline + CpuCompositor over a grid of the previewer's parameters, and
/// writes PREFIX.csv (one row per run) and PREFIX.svg (RMSE against time per frame with the Pareto front).
/// Prints the Pareto front and the error with and without thickness correction to `out`. Throws
/// UsageError, RangeError or IoError for bad options and input.
int benchAccuracy(std::span<const std::string> args, std::ostream& out);

/// The columns of PREFIX.csv, comma-separated, in order (times in ms, errors over premultiplied linear RGBA).
extern const char* const kAccuracyCsvHeader;

/// The usage text of the bench-accuracy command, for the CLI's help.
extern const char* const kBenchAccuracyUsage;

} // namespace slabcast::cli
