// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ostream>
#include <span>
#include <string>

namespace slabcast::cli {

/// `slabcast-cli render DATA [options] -o OUT.exr|OUT.png`: one frame through the slab pipeline and the GL or
/// CPU compositor, tiled for large sizes. Prints what it used and the per-stage times to `out`. Throws
/// UsageError, RangeError or IoError for bad options and input (the caller maps them to exit codes).
int render(std::span<const std::string> args, std::ostream& out);

/// The usage text of the render command, for the CLI's help.
extern const char* const kRenderUsage;

} // namespace slabcast::cli
