// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/transfer_function.h"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

/// A transfer function read from another tool's file, with what could not be carried over.
struct ImportedTransferFunction {
    TransferFunction tf;
    std::vector<std::string> warnings; ///< e.g. "HSV colour space interpolated in RGB"
};

/// Parses a ParaView colour/opacity preset (JSON, ../shared/FORMATS.md section 1): an array of preset
/// objects, or one object; `name` picks one by its "Name" (empty: the first that has RGBPoints). RGBPoints
/// and Points are in data units: their extent becomes the range (UseLogScale gives a log scale), their x
/// the normalized positions. Without Points the opacity is a ramp from 0 to 1, as in ParaView. Midpoints and
/// sharpness other than 0.5 / 0, colour spaces other than RGB, NanColor and above/below-range colours are
/// not kept: each gives a warning. `source` names the file in errors. Throws IoError naming `source` and
/// what was expected (not JSON, no preset, array length not a multiple of 4, values outside [0, 1], ...).
ImportedTransferFunction parseParaViewPreset(std::string_view json, const std::string& source,
                                             const std::string& name = {});
/// Reads and parses a ParaView preset file. Throws IoError naming the path.
ImportedTransferFunction readParaViewPreset(const std::filesystem::path& path, const std::string& name = {});

/// A ParaView preset (JSON array of one object) of `tf` named `name`: RGBPoints and Points in data units,
/// "Discretize": 0 (ParaView otherwise samples 256 entries), "AutomaticRescaleRangeMode": "Never", and
/// UseLogScale for a log scale. ParaView's `ImportPresets` reads it; apply it to the colour and the opacity
/// function separately (FORMATS.md).
std::string paraViewPresetJson(const TransferFunction& tf, const std::string& name);

/// A stable 64-bit hash of everything that decides a transfer function's picture (points, range, scale,
/// unit distance), as 16 hex digits: for file attributes and unique preset names.
std::string transferFunctionHash(const TransferFunction& tf);

} // namespace slabcast
