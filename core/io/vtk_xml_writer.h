// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

#include <bit>
#include <cstddef>
#include <filesystem>
#include <string>

namespace slabcast {

/// How the data arrays of a written VTK XML file are encoded.
enum class VtkXmlEncoding {
    Ascii,         ///< format="ascii": numbers as text
    Binary,        ///< format="binary": base64 inside each <DataArray>
    AppendedRaw,   ///< format="appended", <AppendedData encoding="raw">: raw bytes after '_'
    AppendedBase64 ///< format="appended", <AppendedData encoding="base64">
};

enum class VtkXmlHeaderType { UInt32, UInt64 };

struct VtkXmlWriteOptions {
    VtkXmlEncoding encoding = VtkXmlEncoding::AppendedRaw;
    bool compress = true; ///< vtkZLibDataCompressor blocks (ignored for ascii)
    VtkXmlHeaderType headerType = VtkXmlHeaderType::UInt64;
    std::endian byteOrder = std::endian::little;
    bool doublePoints = true;          ///< Float64 point coordinates (else Float32)
    std::size_t zlibBlockSize = 32768; ///< uncompressed bytes per zlib block, >= 1
};

/// The bytes of a .vtu (VTK XML UnstructuredGrid) file for `volume`: points in absolute coordinates
/// (origin + position), one Float32 point array per Field (named after it), and the cells with their
/// VTK type ids. Throws RangeError for a zero zlibBlockSize.
std::string vtkXmlBytes(const Volume& volume, const VtkXmlWriteOptions& options = {});

/// Writes vtkXmlBytes() to `path` atomically: into "PATH.tmp-XXXXXXXX" in the same folder, flushed and
/// synced, then renamed over `path`. On any failure the temporary file is removed, an existing file at
/// `path` is left untouched, and Error naming `path` is thrown.
void writeVtkXml(const Volume& volume, const std::filesystem::path& path,
                 const VtkXmlWriteOptions& options = {});

} // namespace slabcast
