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

/// The progressive hierarchy file (`.slabh`), format version 1, little-endian; the README documents it byte
/// by byte. A header (magic, version, byte-order mark, level and field counts, points per level, field names
/// and ranges, origin, bounds, source name, size and CRC-32, the header's CRC-32), then one block per level,
/// coarsest first: P_n, then P_(n-1) \ P_n, ..., P_0 \ P_1 (the paper's figure 8), each with its own CRC-32.
inline constexpr std::uint32_t kHierarchyFormatVersion = 1;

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

    std::size_t levelCount() const { return levelPoints.size(); }
    /// Bytes of block b (coarsest = 0): its points and values plus the 20 bytes of framing.
    std::uint64_t blockBytes(std::size_t b) const;
    /// Header plus every block: the size of a complete file.
    std::uint64_t totalBytes() const;
};

/// Where a hierarchy came from, for its header.
struct HierarchySource {
    std::string name;      ///< file name (not the full path)
    std::uint64_t bytes = 0;
    std::uint32_t crc32 = 0; ///< of the source file's bytes (zlib's CRC-32), 0 when unknown
};

/// The file's bytes for `hierarchy`. Throws Error when it is not valid (Hierarchy::isValid).
std::string hierarchyBytes(const Hierarchy& hierarchy, const HierarchySource& source);
/// Writes the file atomically (see writeFileAtomically). Throws IoError naming `path`.
void writeHierarchy(const std::filesystem::path& path, const Hierarchy& hierarchy, const HierarchySource& source);

/// A push parser for progressive loading: bytes go in as they arrive (file chunks, an HTTP reply), and every
/// level becomes usable the moment its block is complete. Memory grows with the bytes received, never with
/// what the header claims; the header's claims are checked against `knownSize` when the size is known, and
/// against the available memory (availableMemory()) before the first block.
class HierarchyStreamReader {
  public:
    /// `source` names the input in errors; `knownSize` is the file size or the HTTP Content-Length.
    explicit HierarchyStreamReader(std::string source, std::optional<std::uint64_t> knownSize = std::nullopt);
    ~HierarchyStreamReader();
    HierarchyStreamReader(const HierarchyStreamReader&) = delete;
    HierarchyStreamReader& operator=(const HierarchyStreamReader&) = delete;

    /// Consumes the next bytes; returns how many levels became complete with them. Throws IoError naming the
    /// source, the byte offset and what was expected (bad magic, a newer version — refused, a header or
    /// block whose CRC-32 fails, counts that do not add up, more data than the file holds).
    std::size_t feed(std::span<const std::byte> bytes);

    bool hasHeader() const;
    const HierarchyHeader& header() const; ///< only when hasHeader()
    std::size_t levelsComplete() const;    ///< complete levels, coarsest first
    bool complete() const;                 ///< every level complete
    std::uint64_t bytesConsumed() const;
    /// Complete level by its block index (0 = coarsest), finalized without spacing statistics.
    std::shared_ptr<const Volume> level(std::size_t coarseIndex) const;

    /// End of input. Returns "" when complete; when the header and some levels arrived, a warning naming the
    /// missing levels ("truncated: levels 1 and 0 (finest) are missing"). Throws IoError when not even the
    /// header or the first level is complete.
    std::string finish();

    /// The levels received, as a Hierarchy (finest first), with the warning of finish() when truncated.
    Hierarchy hierarchy() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// Reads a hierarchy file in chunks through HierarchyStreamReader, calling `onLevel(coarseIndex, level)` as
/// each level completes (for progressive display). A truncated file gives the complete levels, with a warning
/// in Hierarchy::warnings. Throws IoError as the reader does.
Hierarchy readHierarchy(const std::filesystem::path& path,
                        const std::function<void(std::size_t, const std::shared_ptr<const Volume>&)>& onLevel = {});

/// True when `path` starts with the hierarchy magic.
bool looksLikeHierarchy(const std::filesystem::path& path);

/// zlib's CRC-32 of a whole file (for HierarchySource). Throws IoError naming the path.
std::uint32_t fileCrc32(const std::filesystem::path& path);

} // namespace slabcast
