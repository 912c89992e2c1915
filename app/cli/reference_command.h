// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ostream>
#include <span>
#include <string>

namespace slabcast::cli {

/// `slabcast-cli reference DATA [render's data, camera, transfer-function, size, field and --level options]
/// [--threads N] -o OUT.exr|OUT.png`: the exact reference image (ReferenceRenderer over the file's cells
/// split into tetrahedra, or the 3D Delaunay tetrahedra of the points). Prints the tets, intervals and time
/// to `out`. Throws UsageError, RangeError or IoError for bad options and input.
int reference(std::span<const std::string> args, std::ostream& out);

/// The usage text of the reference command, for the CLI's help.
extern const char* const kReferenceUsage;

} // namespace slabcast::cli
