// SPDX-License-Identifier: BSD-3-Clause
// Test-only: a version-1 `.slabh` file made from a version-2 one (the writer writes version 2 only), and the
// CRC-32 to reseal a block after a test edits it.
#pragma once

#include "hierarchy/hierarchy_file.h"

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>

namespace slabcast::test {

inline std::span<const std::byte> asBytes(std::string_view s) {
    return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

/// The header of a complete or partial file (as far as its bytes hold it).
inline HierarchyHeader headerOf(std::string_view bytes) {
    HierarchyStreamReader probe("probe");
    probe.feed(asBytes(bytes));
    return probe.header();
}

/// zlib's CRC-32 (polynomial 0xEDB88320), bit by bit: what the format specifies, written independently.
inline std::uint32_t crc32Of(std::string_view bytes) {
    std::uint32_t c = 0xffffffffu;
    for (const char ch : bytes) {
        c ^= static_cast<unsigned char>(ch);
        for (int k = 0; k < 8; ++k)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return ~c;
}

/// Overwrites the u32 CRC-32 that ends the region [begin, end) with the region's own, after an edit inside
/// it.
inline void resealCrc(std::string& bytes, std::uint64_t begin, std::uint64_t end) {
    const std::uint32_t c = crc32Of(std::string_view(bytes).substr(begin, end - 4 - begin));
    std::memcpy(bytes.data() + end - 4, &c, 4);
}

/// The version-1 file of the same hierarchy: version 2 less its boundary-surface block, with version 1 in the
/// header (the header is otherwise the same in both versions) and the header's CRC-32 recomputed.
inline std::string version1Bytes(const std::string& version2) {
    const HierarchyHeader header = headerOf(version2);
    std::string bytes = version2;
    bytes.erase(header.headerBytes, header.boundaryBytes);
    const std::uint32_t one = 1;
    std::memcpy(bytes.data() + 8, &one, 4);
    resealCrc(bytes, 0, header.headerBytes);
    return bytes;
}

} // namespace slabcast::test
