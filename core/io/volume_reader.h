// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "io/file_buffer.h"

#include <filesystem>
#include <optional>
#include <string_view>

namespace slabcast {

enum class FileFormat { VtkXml, LegacyVtk, Plot3d, PointList, Gmsh, Enzo };

std::string_view formatName(FileFormat format);

struct ReadOptions {
    /// PLOT3D solution (.q) file for a grid (.xyz) file; empty: look for a sibling whose name has "q" for
    /// "xyz" (bluntfinxyz.bin -> bluntfinq.bin), else read the grid alone.
    std::filesystem::path plot3dSolution;
    /// Keep the cells of files that have them (only the reference renderer needs them).
    bool keepCells = true;
};

/// Recognises a format from the file's content (magic words, structure), falling back on the extension
/// only where the content has no signature (PLOT3D). nullopt when nothing matches.
std::optional<FileFormat> sniffFormat(const FileBuffer& file);

/// Reads any supported file. Throws IoError naming the file, the offset or line, and what was expected.
Volume readVolume(const std::filesystem::path& path, const ReadOptions& options = {});

// Content signatures of the formats that have no magic word (binary PLOT3D; Enzo's text files).
bool looksLikePlot3dGrid(const FileBuffer& file);
bool looksLikeEnzo(const FileBuffer& file);

// One reader per format; each throws IoError for bad input and calls Volume::finalize() last.
Volume readVtkXml(const FileBuffer& file, const ReadOptions& options);
Volume readLegacyVtk(const FileBuffer& file, const ReadOptions& options);
Volume readPlot3d(const FileBuffer& file, const ReadOptions& options);
Volume readPointList(const FileBuffer& file, const ReadOptions& options);
Volume readGmsh(const FileBuffer& file, const ReadOptions& options);
Volume readEnzo(const FileBuffer& file, const ReadOptions& options);

} // namespace slabcast
