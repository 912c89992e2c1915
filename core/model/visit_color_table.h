// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/transfer_function.h"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

/// The colours of a VisIt colour table, with what could not be carried over.
struct VisItColorTable {
    std::vector<ColorPoint> colors; ///< sorted by t; rgb = VisIt's 0-255 components / 255 (as exported)
    std::vector<std::string> warnings; ///< alpha other than 255, discrete tables, unsorted points
};

/// Parses a VisIt colour table (`.ct` XML, ../shared/FORMATS.md section 4): every `ColorControlPoint`
/// object of the `ColorControlPointList`, with `colors` (3 or 4 integers in [0, 255], RGB[A]) and
/// `position` (normalized, in [0, 1]). Points are sorted by position. Alpha is not kept (opacity is a
/// separate attribute of VisIt's volume plot): alpha other than 255 gives a warning, as a discreteFlag
/// does (interpolated linearly here). Throws IoError naming `source` and the line: malformed XML, no
/// control point, a point without colors or position, a number that is not one or is out of range.
VisItColorTable parseVisItColorTable(std::string_view xml, const std::string& source);
/// Reads and parses a `.ct` file. Throws IoError naming the path.
VisItColorTable readVisItColorTable(const std::filesystem::path& path);

} // namespace slabcast
