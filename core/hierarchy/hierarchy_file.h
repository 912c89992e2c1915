// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "hierarchy/hierarchy.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace slabcast {

/// The progressive hierarchy file (`.slabh`), format version 2, little-endian; core/hierarchy/slabh_format.md
/// documents it byte by byte. A header (magic, version, byte-order mark, level and field counts, points per
/// level, field names and ranges, origin, bounds, source name, size and CRC-32, the header's CRC-32), then
/// the data's boundary surface (version 2; Hierarchy::boundary), then one block per level, coarsest first:
/// P_n, then P_(n-1) \ P_n, ..., P_0 \ P_1 (the paper's figure 8), each block with its own CRC-32. Writers
/// write version 2; readers read versions 1 (no surface) and 2.
inline constexpr std::uint32_t kHierarchyFormatVersion = 2;

struct HierarchyFieldInfo {
    std::string name, array;
    std::int32_t component = -1;
    double min = 0.0, max = 0.0; ///< over the finest level's finite values (NaN when there are none)
};

struct HierarchyHeader {
    std::uint32_t version = kHierarchyFormatVersion;
    std::vector<std::uint64_t> levelPoints; ///< points per level, coarsest first, strictly increasing
    std::vector<HierarchyFieldInfo> fields;
    glm::dvec3 origin{0.0};
    Bounds bounds;
    std::uint64_t duplicatesMerged = 0;
    std::string sourceName;
    std::uint64_t sourceBytes = 0;
    std::uint32_t sourceCrc32 = 0;
    std::uint64_t headerBytes = 0;
    /// The boundary-surface block that follows the header (version 2; all 0 in version 1): its size, 76 bytes
    /// of framing plus 12 per vertex and 12 per triangle, and the counts it claims.
    std::uint64_t boundaryBytes = 0;
    std::uint64_t boundaryVertices = 0, boundaryTriangles = 0;

    std::size_t levelCount() const { return levelPoints.size(); }
    /// Bytes of block b (coarsest = 0): its points and values plus the 20 bytes of framing.
    std::uint64_t blockBytes(std::size_t b) const;
    /// Offset of level block b (coarsest = 0) in the file: after the header, the boundary surface and blocks
    /// 0 .. b-1.
    std::uint64_t blockOffset(std::size_t b) const;
    /// Header, boundary surface and every block: the size of a complete file.
    std::uint64_t totalBytes() const;
};

/// Where a hierarchy came from, for its header.
struct HierarchySource {
    std::string name;      ///< file name (not the full path)
    std::uint64_t bytes = 0;
    std::uint32_t crc32 = 0; ///< of the source file's bytes (zlib's CRC-32), 0 when unknown
};

/// The file's bytes for `hierarchy` (version 2; a null Hierarchy::boundary is written as an empty surface of
/// source None). Throws Error when it is not valid (Hierarchy::isValid), or its boundary surface is not (an
/// index outside its vertices, a triangle list not in threes, 2^32 or more vertices).
std::string hierarchyBytes(const Hierarchy& hierarchy, const HierarchySource& source);
/// Writes the file atomically (see writeFileAtomically). Throws IoError naming `path`.
void writeHierarchy(const std::filesystem::path& path, const Hierarchy& hierarchy, const HierarchySource& source);

/// A push parser for progressive loading: bytes go in as they arrive (file chunks, an HTTP reply); the
/// boundary surface becomes usable the moment its block is complete, before the coarsest level, and every
/// level the moment its block is complete. Memory grows with the bytes received, never with what the header
/// or the surface block claims; their claims are checked against `knownSize` when the size is known, and
/// against the available memory (availableMemory()) before anything of that size is allocated.
class HierarchyStreamReader {
  public:
    /// `source` names the input in errors; `knownSize` is the file size or the HTTP Content-Length.
    explicit HierarchyStreamReader(std::string source, std::optional<std::uint64_t> knownSize = std::nullopt);
    ~HierarchyStreamReader();
    HierarchyStreamReader(const HierarchyStreamReader&) = delete;
    HierarchyStreamReader& operator=(const HierarchyStreamReader&) = delete;

    /// Consumes the next bytes; returns how many levels became complete with them. Throws IoError naming the
    /// source, the byte offset and what was expected (bad magic, a newer version — refused, a header or
    /// block whose CRC-32 fails, counts that do not add up or do not fit in the file or the memory, a surface
    /// index outside its vertices, a non-finite coordinate, more data than the file holds).
    std::size_t feed(std::span<const std::byte> bytes);

    /// The header is complete, and in version 2 the boundary-surface block's counts too, so that every field
    /// of header() is known (totalBytes() included).
    bool hasHeader() const;
    const HierarchyHeader& header() const; ///< only when hasHeader()
    /// The boundary-surface block is complete (version 2; always false for a version-1 file, which has none).
    /// It comes before the first level: hasBoundary() holds whenever levelsComplete() > 0 in version 2.
    bool hasBoundary() const;
    /// The data's boundary surface once hasBoundary() (possibly empty, of source None: the file says there is
    /// none); null before, and for a version-1 file.
    std::shared_ptr<const BoundarySurface> boundary() const;
    std::size_t levelsComplete() const;    ///< complete levels, coarsest first
    bool complete() const;                 ///< every level complete
    std::uint64_t bytesConsumed() const;
    /// Complete level by its block index (0 = coarsest), finalized without spacing statistics.
    std::shared_ptr<const Volume> level(std::size_t coarseIndex) const;

    /// End of input. Returns "" when complete; when the header and some levels arrived, a warning naming the
    /// missing levels ("truncated: levels 1 and 0 (finest) are missing"). Throws IoError when not even the
    /// header, the boundary surface or the first level is complete.
    std::string finish();

    /// The levels received, as a Hierarchy (finest first), with boundary() as its boundary. (The warning of
    /// finish() is the caller's to add, as readHierarchy() does.)
    Hierarchy hierarchy() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// Reads a hierarchy file in chunks through HierarchyStreamReader, calling `onLevel(coarseIndex, level)` as
/// each level completes (for progressive display). A truncated file gives the complete levels, with a warning
/// in Hierarchy::warnings. Hierarchy::boundary is the file's surface (null for a version-1 file). Throws
/// IoError as the reader does.
Hierarchy readHierarchy(const std::filesystem::path& path,
                        const std::function<void(std::size_t, const std::shared_ptr<const Volume>&)>& onLevel = {});

/// True when `path` starts with the hierarchy magic.
bool looksLikeHierarchy(const std::filesystem::path& path);

/// zlib's CRC-32 of a whole file (for HierarchySource). Throws IoError naming the path.
std::uint32_t fileCrc32(const std::filesystem::path& path);

} // namespace slabcast
