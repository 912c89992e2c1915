// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

#include <string>

namespace slabcast {

/// A person's summary of a volume: format, points, cells by type, bounds, spacing, fields with ranges and
/// NaN/Inf counts, memory and warnings. Used by `slabcast-cli info` and the workbench.
std::string describeVolume(const Volume& volume);

/// The same facts as a JSON object (keys: path, format, points, cells {total, skipped, by_type,
/// skipped_by_type [{scheme ("vtk" or "gmsh"), type, name, count}]}, bounds
/// {min, max}, origin, spacing {sampled, duplicates, min, median, max}, fields [{name, array, component,
/// min, max, min_positive, mean, nan, inf}], memory_bytes, warnings). Non-finite numbers are written as null.
std::string volumeToJson(const Volume& volume);

/// "1,234,567"
std::string withThousands(std::uint64_t n);
/// "12.3 MiB"
std::string humanBytes(std::uint64_t bytes);

} // namespace slabcast
