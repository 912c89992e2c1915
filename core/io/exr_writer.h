// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "render/image.h"

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace slabcast {

/// Storage type of the R, G, B, A channels of an EXR file.
enum class ExrPixelType {
    Half,  ///< 16-bit float: about 3 decimal digits, largest finite value 65504 (larger values become inf)
    Float, ///< 32-bit float: the compositor's values exactly (with a lossless compression)
};

/// OpenEXR compression. None, Rle, Zips, Zip and Piz are lossless; Pxr24 rounds floats to 24 bits; B44,
/// B44a, Dwaa and Dwab are lossy.
enum class ExrCompression { None, Rle, Zips, Zip, Piz, Pxr24, B44, B44a, Dwaa, Dwab };

/// How an EXR file is written.
struct ExrWriteOptions {
    ExrPixelType pixelType = ExrPixelType::Half;
    ExrCompression compression = ExrCompression::Zip;
    /// Tiled (tileSize x tileSize tiles, one level) instead of scanlines.
    bool tiled = false;
    int tileSize = 64; ///< pixels per tile side, in [8, 4096]; tiled only
    /// Extra header attributes, stored as EXR string attributes (camera, transfer function, data set...).
    /// Keys are unique, not empty, and not one of the attributes every EXR header has (channels, compression,
    /// dataWindow, displayWindow, lineOrder, pixelAspectRatio, screenWindowCenter, screenWindowWidth, tiles).
    std::vector<std::pair<std::string, std::string>> attributes = {};
};

/// What readExrInfo() finds in a file's header.
struct ExrInfo {
    int width = 0;
    int height = 0;
    ExrPixelType pixelType = ExrPixelType::Half; ///< of the R channel (Float for any 32-bit type)
    ExrCompression compression = ExrCompression::None;
    bool tiled = false;
    int tileWidth = 0; ///< 0 for scanline files
    int tileHeight = 0;
    std::vector<std::string> channels; ///< channel names, in the file's (alphabetical) order
    /// every string attribute but the reserved ones (see ExrWriteOptions::attributes), sorted by key
    std::vector<std::pair<std::string, std::string>> attributes;
};

/// Writes `image` (premultiplied RGBA, row 0 at the top) as an EXR file of channels R, G, B, A, data
/// and display window (0, 0) - (width - 1, height - 1), increasing-y line order. Atomic: the data goes to a
/// temporary file in the same folder, which is flushed to disk and renamed onto `path` only when complete;
/// on any failure the temporary file is removed and a previous file at `path` is left as it was.
/// Throws RangeError for an empty image, a tile size outside [8, 4096], an empty, duplicate or reserved
/// attribute key; IoError naming `path` when the file cannot be written (missing or unwritable folder, full
/// disk, ...).
void writeExr(const std::filesystem::path& path, const ImageRgba& image, const ExrWriteOptions& options = {});

/// Writes an EXR file band by band, for frames rendered in tiles that never exist whole in memory (a
/// 32768 x 32768 float frame is 16 GiB): rows are given top to bottom, in bands of any height, and only the
/// current band (plus, for tiled files, one row of tiles) is held. Atomic as writeExr(): the file appears at
/// `path` only on commit(); destroying the writer before, or any failure, removes the temporary file and
/// leaves a previous file intact.
class ExrStreamWriter {
  public:
    /// Creates the temporary file next to `path` and writes the header. Throws RangeError for a side outside
    /// [1, 65536] and for bad options (see writeExr); IoError naming `path` when the file cannot be created.
    ExrStreamWriter(const std::filesystem::path& path, int width, int height, const ExrWriteOptions& options = {});
    ~ExrStreamWriter();
    ExrStreamWriter(const ExrStreamWriter&) = delete;
    ExrStreamWriter& operator=(const ExrStreamWriter&) = delete;

    int width() const;
    int height() const;
    int rowsWritten() const;

    /// Appends whole rows (premultiplied RGBA, width() pixels each) below those written so far.
    /// Throws RangeError when the pixels are not whole rows, exceed the rows left, or the writer is finished;
    /// IoError naming the path when writing fails (the writer is then finished and the temporary removed).
    void writeRows(std::span<const glm::vec4> pixels);

    /// After the last row: flushes the file to disk and renames it onto the path. Throws RangeError when
    /// rows are missing or it was already committed, IoError naming the path when the file cannot be
    /// completed or renamed; on any failure the temporary file is removed.
    void commit();

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// Reads the R, G, B, A channels of an EXR file (scanline or tiled, any pixel type and compression) into an
/// image with row 0 at the top of the data window. A missing colour channel reads as 0, a missing A as 1.
/// Throws IoError naming `path` when the file cannot be opened or decoded, or its data window is not a
/// valid ImageRgba size.
ImageRgba readExr(const std::filesystem::path& path);

/// Reads only the header of an EXR file. Throws IoError naming `path` as readExr().
ExrInfo readExrInfo(const std::filesystem::path& path);

/// "none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab".
const char* exrCompressionName(ExrCompression compression);

} // namespace slabcast
