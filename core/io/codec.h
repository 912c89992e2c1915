// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/error.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

/// deflate's largest expansion is about 1032:1 (a 258-byte match costs at least two bits); a zlib stream
/// of N compressed bytes can therefore never inflate to more than maxInflatedSize(N).
inline constexpr std::uint64_t kZlibMaxRatio = 1032;

/// Upper bound on what `compressedBytes` bytes of zlib data can inflate to (ratio plus a small allowance
/// for the stream's header, trailer and block headers). Saturates instead of overflowing.
std::uint64_t maxInflatedSize(std::uint64_t compressedBytes);

/// Strict incremental base64 decoding of a range [begin, end) of a text. Whitespace is skipped; any other
/// character outside the base64 alphabet throws IoError naming `path` and its absolute byte offset.
/// Padding ('=') ends a quantum, after which another stream may follow: VTK encodes a compressed array's
/// header and its data as two separate base64 streams, so the decoder returns their concatenation.
class Base64Decoder {
  public:
    Base64Decoder(std::filesystem::path path, std::string_view text, std::size_t begin, std::size_t end);

    /// Appends exactly `count` decoded bytes to `out`. Throws IoError for a bad character, for misplaced
    /// padding, or when the text ends first ("`what`: the base64 data ends after N of M bytes").
    void read(std::size_t count, std::vector<std::byte>& out, std::string_view what);
    /// Decodes everything up to the end of the range.
    std::vector<std::byte> readAll();

    /// Absolute offset of the next text byte not yet decoded.
    std::size_t offset() const { return m_pos; }
    /// An upper bound on the bytes the rest of the range can decode to (check claims against it before
    /// allocating).
    std::uint64_t maxRemaining() const;

  private:
    /// Decodes the next quantum into m_pending; false at the end of the range (nothing left but spaces).
    bool decodeQuantum();

    std::filesystem::path m_path;
    std::string_view m_text;
    std::size_t m_pos;
    std::size_t m_end;
    unsigned char m_pending[3] = {};
    int m_pendingBegin = 0, m_pendingEnd = 0;
};

/// Standard base64 (RFC 4648) with padding, no line breaks.
std::string encodeBase64(std::span<const std::byte> bytes);

/// Inflates one zlib stream into exactly `out.size()` bytes. Throws IoError at byte `offset` of `path`
/// (the offset of the compressed block, for messages) when the stream is corrupt, truncated, or inflates
/// to fewer or more bytes than expected. Never writes outside `out`.
void inflateExact(std::span<const std::byte> compressed, std::span<std::byte> out,
                  const std::filesystem::path& path, std::uint64_t offset);

/// Compresses `bytes` as one zlib stream (level 0..9, -1 for zlib's default). Throws Error when zlib fails.
std::vector<std::byte> deflateBytes(std::span<const std::byte> bytes, int level = -1);

} // namespace slabcast
