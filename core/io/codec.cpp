// SPDX-License-Identifier: BSD-3-Clause
#include "io/codec.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <limits>

namespace slabcast {

namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
constexpr signed char kInvalid = -1, kSpace = -2, kPad = -3;

constexpr std::array<signed char, 256> makeTable() {
    std::array<signed char, 256> t{};
    for (auto& v : t)
        v = kInvalid;
    for (int i = 0; i < 64; ++i)
        t[static_cast<unsigned char>(kAlphabet[i])] = static_cast<signed char>(i);
    for (unsigned char c : {' ', '\t', '\r', '\n', '\f', '\v'})
        t[c] = kSpace;
    t['='] = kPad;
    return t;
}
constexpr std::array<signed char, 256> kTable = makeTable();

std::string describeChar(char c) {
    const auto u = static_cast<unsigned char>(c);
    char buf[32];
    if (u >= 0x21 && u < 0x7f)
        std::snprintf(buf, sizeof buf, "'%c' (0x%02x)", c, u);
    else
        std::snprintf(buf, sizeof buf, "byte 0x%02x", u);
    return buf;
}

} // namespace

std::uint64_t maxInflatedSize(std::uint64_t compressedBytes) {
    constexpr std::uint64_t kSlack = 1024;
    if (compressedBytes > (std::numeric_limits<std::uint64_t>::max() - kSlack) / kZlibMaxRatio)
        return std::numeric_limits<std::uint64_t>::max();
    return compressedBytes * kZlibMaxRatio + kSlack;
}

// ---- base64 -----------------------------------------------------------------------------------------

Base64Decoder::Base64Decoder(std::filesystem::path path, std::string_view text, std::size_t begin,
                             std::size_t end)
    : m_path(std::move(path)), m_text(text), m_pos(std::min(begin, text.size())),
      m_end(std::clamp(end, m_pos, text.size())) {}

std::uint64_t Base64Decoder::maxRemaining() const {
    return static_cast<std::uint64_t>(m_pendingEnd - m_pendingBegin) + (m_end - m_pos + 3) / 4 * 3;
}

bool Base64Decoder::decodeQuantum() {
    unsigned values[4] = {};
    std::size_t offsets[4] = {};
    int count = 0, pads = 0;
    while (count < 4) {
        if (m_pos >= m_end) {
            if (count == 0) return false;
            throw IoError::atByte(m_path, offsets[0],
                                  "incomplete base64 quantum: " + std::to_string(count) +
                                      " characters before the end of the data, expected 4");
        }
        const char c = m_text[m_pos];
        const signed char v = kTable[static_cast<unsigned char>(c)];
        if (v == kSpace) {
            ++m_pos;
            continue;
        }
        if (v == kInvalid)
            throw IoError::atByte(m_path, m_pos, "invalid base64 character " + describeChar(c));
        if (v == kPad) {
            if (count < 2) throw IoError::atByte(m_path, m_pos, "misplaced base64 padding '='");
            ++pads;
        } else {
            if (pads > 0)
                throw IoError::atByte(m_path, m_pos,
                                      "base64 character " + describeChar(c) + " after padding '='");
            values[count - pads] = static_cast<unsigned>(v);
        }
        offsets[count] = m_pos;
        ++count;
        ++m_pos;
    }
    const unsigned bits = (values[0] << 18) | (values[1] << 12) | (values[2] << 6) | values[3];
    m_pending[0] = static_cast<unsigned char>(bits >> 16);
    m_pending[1] = static_cast<unsigned char>(bits >> 8);
    m_pending[2] = static_cast<unsigned char>(bits);
    m_pendingBegin = 0;
    m_pendingEnd = 3 - pads;
    return true;
}

void Base64Decoder::read(std::size_t count, std::vector<std::byte>& out, std::string_view what) {
    const std::size_t wanted = count;
    while (count > 0) {
        if (m_pendingBegin == m_pendingEnd) {
            // Fast path: four alphabet characters in a row, no spaces or padding.
            while (count >= 3 && m_end - m_pos >= 4) {
                const auto* p = reinterpret_cast<const unsigned char*>(m_text.data() + m_pos);
                const signed char a = kTable[p[0]], b = kTable[p[1]], c = kTable[p[2]], d = kTable[p[3]];
                if ((a | b | c | d) < 0) break;
                const unsigned bits =
                    (unsigned(a) << 18) | (unsigned(b) << 12) | (unsigned(c) << 6) | unsigned(d);
                out.push_back(static_cast<std::byte>(bits >> 16));
                out.push_back(static_cast<std::byte>(bits >> 8));
                out.push_back(static_cast<std::byte>(bits));
                m_pos += 4;
                count -= 3;
            }
            if (count == 0) break;
            if (!decodeQuantum())
                throw IoError::atByte(m_path, m_pos,
                                      std::string(what) + ": the base64 data ends after " +
                                          std::to_string(wanted - count) + " of " + std::to_string(wanted) +
                                          " bytes");
        }
        while (count > 0 && m_pendingBegin < m_pendingEnd) {
            out.push_back(static_cast<std::byte>(m_pending[m_pendingBegin++]));
            --count;
        }
    }
}

std::vector<std::byte> Base64Decoder::readAll() {
    std::vector<std::byte> out;
    out.reserve(static_cast<std::size_t>(maxRemaining()));
    for (;;) {
        while (m_pendingBegin < m_pendingEnd)
            out.push_back(static_cast<std::byte>(m_pending[m_pendingBegin++]));
        if (!decodeQuantum()) break;
    }
    return out;
}

std::string encodeBase64(std::span<const std::byte> bytes) {
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    auto at = [&](std::size_t k) { return static_cast<unsigned>(bytes[k]); };
    for (; i + 3 <= bytes.size(); i += 3) {
        const unsigned bits = (at(i) << 16) | (at(i + 1) << 8) | at(i + 2);
        out += kAlphabet[(bits >> 18) & 63];
        out += kAlphabet[(bits >> 12) & 63];
        out += kAlphabet[(bits >> 6) & 63];
        out += kAlphabet[bits & 63];
    }
    const std::size_t left = bytes.size() - i;
    if (left > 0) {
        const unsigned bits = (at(i) << 16) | (left == 2 ? at(i + 1) << 8 : 0u);
        out += kAlphabet[(bits >> 18) & 63];
        out += kAlphabet[(bits >> 12) & 63];
        out += left == 2 ? kAlphabet[(bits >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

// ---- zlib -------------------------------------------------------------------------------------------

void inflateExact(std::span<const std::byte> compressed, std::span<std::byte> out,
                  const std::filesystem::path& path, std::uint64_t offset) {
    auto fail = [&](const std::string& message) -> void {
        throw IoError::atByte(path, offset,
                              "zlib block (" + std::to_string(compressed.size()) + " bytes, " +
                                  std::to_string(out.size()) + " expected uncompressed): " + message);
    };
    z_stream zs{};
    if (inflateInit(&zs) != Z_OK) fail("cannot initialise zlib");
    struct End {
        z_stream* s;
        ~End() { inflateEnd(s); }
    } end{&zs};

    // zlib counts in uInt (32 bits): feed both buffers in chunks.
    constexpr std::size_t kChunk = std::size_t(1) << 30;
    std::size_t inPos = 0, outPos = 0;
    unsigned char probe = 0;
    bool probing = false;
    int stalls = 0;
    for (;;) {
        if (zs.avail_in == 0 && inPos < compressed.size()) {
            const std::size_t n = std::min(compressed.size() - inPos, kChunk);
            zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(compressed.data() + inPos));
            zs.avail_in = static_cast<uInt>(n);
            inPos += n;
        }
        if (zs.avail_out == 0) {
            if (outPos < out.size()) {
                const std::size_t n = std::min(out.size() - outPos, kChunk);
                zs.next_out = reinterpret_cast<Bytef*>(out.data() + outPos);
                zs.avail_out = static_cast<uInt>(n);
                outPos += n;
            } else {
                // Everything expected is there: one more byte would mean the block is longer than claimed.
                probing = true;
                zs.next_out = &probe;
                zs.avail_out = 1;
            }
        }
        const uInt inBefore = zs.avail_in, outBefore = zs.avail_out;
        const int ret = inflate(&zs, Z_NO_FLUSH);
        if (probing && zs.avail_out == 0) fail("inflates to more bytes than expected");
        if (ret == Z_STREAM_END) break;
        if (ret == Z_NEED_DICT) fail("needs a preset dictionary");
        if (ret == Z_DATA_ERROR) fail(std::string("corrupt data (") + (zs.msg ? zs.msg : "invalid") + ")");
        if (ret == Z_MEM_ERROR) fail("out of memory");
        const bool progress = zs.avail_in != inBefore || zs.avail_out != outBefore;
        if (ret == Z_BUF_ERROR || !progress) {
            if (zs.avail_in == 0 && inPos >= compressed.size())
                fail("truncated: the compressed data ends after " +
                     std::to_string(outPos - (probing ? 0 : zs.avail_out)) + " uncompressed bytes");
            if (++stalls > 4) fail("zlib makes no progress");
        } else {
            stalls = 0;
        }
    }
    const std::size_t produced = probing ? out.size() : outPos - zs.avail_out;
    if (produced != out.size()) fail("inflates to only " + std::to_string(produced) + " bytes");
}

std::vector<std::byte> deflateBytes(std::span<const std::byte> bytes, int level) {
    if (bytes.size() > std::numeric_limits<uLong>::max() / 2)
        throw Error("zlib: block too large to compress");
    uLongf size = compressBound(static_cast<uLong>(bytes.size()));
    std::vector<std::byte> out(size);
    const int ret =
        compress2(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(bytes.data()),
                  static_cast<uLong>(bytes.size()), level);
    if (ret != Z_OK) throw Error("zlib compression failed (code " + std::to_string(ret) + ")");
    out.resize(size);
    return out;
}

} // namespace slabcast
