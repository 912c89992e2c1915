// SPDX-License-Identifier: BSD-3-Clause
#include "hierarchy/hierarchy_file.h"

#include "data/error.h"
#include "data/memory_budget.h"
#include "io/atomic_file.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

namespace slabcast {
namespace {

// PNG-style magic: a non-ASCII byte, the name, CR LF, ^Z, LF — catches text-mode and 7-bit transfers.
constexpr unsigned char kMagic[8] = {0x89, 'S', 'L', 'H', '\r', '\n', 0x1a, '\n'};
constexpr unsigned char kBlockMagic[4] = {'S', 'L', 'B', 'K'};
constexpr std::uint32_t kByteOrderMark = 0x01020304;
constexpr std::uint32_t kMaxLevels = 64;
constexpr std::uint32_t kMaxFields = 1024;
constexpr std::uint32_t kMaxName = 4096;
constexpr std::uint64_t kMaxHeaderBytes = 16u << 20;
constexpr std::uint64_t kBlockFraming = 4 + 4 + 8 + 4; // magic, index, count, CRC

std::uint32_t crc(const void* data, std::size_t n, std::uint32_t seed = 0) {
    const auto* p = static_cast<const Bytef*>(data);
    uLong c = seed;
    while (n > 0) {
        const auto chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
        c = crc32(c, p, chunk);
        p += chunk;
        n -= chunk;
    }
    return std::uint32_t(c);
}

// Little-endian writer. (The machines Slabcast runs on are little-endian; the byte-order mark lets a
// reader on another machine refuse clearly rather than misread.)
struct Writer {
    std::string bytes;
    template <typename T>
    void put(T v) {
        static_assert(std::is_trivially_copyable_v<T>);
        char raw[sizeof(T)];
        std::memcpy(raw, &v, sizeof(T));
        bytes.append(raw, sizeof(T));
    }
    void putString(const std::string& s) {
        put(std::uint32_t(s.size()));
        bytes.append(s);
    }
    void putRaw(const void* data, std::size_t n) { bytes.append(static_cast<const char*>(data), n); }
};

std::string levelName(std::size_t coarseIndex, std::size_t levelCount) {
    // Level numbers count from the finest (0), as the paper's P_i.
    const std::size_t level = levelCount - 1 - coarseIndex;
    return std::to_string(level) + (level == 0 ? " (the finest)" : "");
}

} // namespace

std::uint64_t HierarchyHeader::blockBytes(std::size_t b) const {
    const std::uint64_t points = levelPoints[b] - (b > 0 ? levelPoints[b - 1] : 0);
    return kBlockFraming + points * (12 + 4 * std::uint64_t(fields.size()));
}

std::uint64_t HierarchyHeader::totalBytes() const {
    std::uint64_t total = headerBytes;
    for (std::size_t b = 0; b < levelPoints.size(); ++b)
        total += blockBytes(b);
    return total;
}

std::string hierarchyBytes(const Hierarchy& h, const HierarchySource& source) {
    if (!h.isValid()) throw Error("hierarchyBytes: the hierarchy is not a chain of prefixes");
    const Volume& finest = *h.levels[0];
    Writer w;
    w.putRaw(kMagic, sizeof kMagic);
    w.put(kHierarchyFormatVersion);
    w.put(kByteOrderMark);
    const std::size_t headerSizeAt = w.bytes.size();
    w.put(std::uint64_t(0)); // patched below
    const std::size_t levels = h.levels.size();
    w.put(std::uint32_t(levels));
    w.put(std::uint32_t(finest.fields.size()));
    for (std::size_t k = levels; k-- > 0;)
        w.put(std::uint64_t(h.levelCounts[k])); // coarsest first
    for (int c = 0; c < 3; ++c)
        w.put(finest.origin[c]);
    for (int c = 0; c < 3; ++c)
        w.put(finest.bounds().min[c]);
    for (int c = 0; c < 3; ++c)
        w.put(finest.bounds().max[c]);
    w.put(std::uint64_t(h.duplicatesMerged));
    for (const Field& f : finest.fields) {
        w.putString(f.name);
        w.putString(f.array);
        w.put(std::int32_t(f.component));
        w.put(f.stats.min);
        w.put(f.stats.max);
    }
    w.putString(source.name);
    w.put(source.bytes);
    w.put(source.crc32);
    w.put(std::uint32_t(0)); // reserved
    const std::uint64_t headerBytes = w.bytes.size() + 4;
    std::memcpy(w.bytes.data() + headerSizeAt, &headerBytes, sizeof headerBytes);
    w.put(crc(w.bytes.data(), w.bytes.size()));

    for (std::size_t b = 0; b < levels; ++b) {
        const std::size_t k = levels - 1 - b; // the level whose new points this block holds
        const std::size_t begin = k + 1 < levels ? h.levelCounts[k + 1] : 0, end = h.levelCounts[k];
        const std::size_t blockStart = w.bytes.size();
        w.putRaw(kBlockMagic, sizeof kBlockMagic);
        w.put(std::uint32_t(b));
        w.put(std::uint64_t(end - begin));
        w.putRaw(finest.positions.data() + begin, (end - begin) * sizeof(glm::vec3));
        for (const Field& f : finest.fields)
            w.putRaw(f.values.data() + begin, (end - begin) * sizeof(float));
        w.put(crc(w.bytes.data() + blockStart, w.bytes.size() - blockStart));
    }
    return std::move(w.bytes);
}

void writeHierarchy(const std::filesystem::path& path, const Hierarchy& hierarchy, const HierarchySource& source) {
    writeFileAtomically(path, hierarchyBytes(hierarchy, source));
}

struct HierarchyStreamReader::Impl {
    std::string source;
    std::optional<std::uint64_t> knownSize;
    std::uint64_t consumed = 0;  ///< bytes fed so far
    std::string pending;         ///< bytes of the header or the current block not yet complete
    bool haveHeader = false;
    HierarchyHeader header;
    std::size_t blocksDone = 0;
    // The finest level's arrays so far (points of the completed blocks, in file order).
    std::vector<glm::vec3> positions;
    std::vector<std::vector<float>> values;
    std::vector<std::shared_ptr<const Volume>> levels; ///< by block index (coarsest first)

    [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const {
        throw IoError(source, "at byte " + std::to_string(offset) + ": " + what);
    }

    // Header parsing over `pending` once it holds the whole header. Returns false while incomplete.
    bool parseHeader() {
        if (pending.size() < 24) {
            // Check the magic as soon as it is there, so that a wrong file fails at once.
            if (pending.size() >= 8 && std::memcmp(pending.data(), kMagic, 8) != 0)
                fail(0, "not a Slabcast hierarchy (.slabh): wrong magic bytes");
            return false;
        }
        if (std::memcmp(pending.data(), kMagic, 8) != 0) fail(0, "not a Slabcast hierarchy (.slabh): wrong magic bytes");
        std::uint32_t version, bom;
        std::uint64_t headerBytes;
        std::memcpy(&version, pending.data() + 8, 4);
        std::memcpy(&bom, pending.data() + 12, 4);
        std::memcpy(&headerBytes, pending.data() + 16, 8);
        if (bom != kByteOrderMark) fail(12, "byte-order mark is not little-endian 0x01020304");
        if (version > kHierarchyFormatVersion)
            fail(8, "format version " + std::to_string(version) + " is newer than this Slabcast reads (" +
                        std::to_string(kHierarchyFormatVersion) + "); update Slabcast");
        if (version == 0) fail(8, "format version 0 does not exist");
        if (headerBytes < 24 + 8 + 4 || headerBytes > kMaxHeaderBytes)
            fail(16, "header size " + std::to_string(headerBytes) + " outside [36, 16 MiB]");
        if (knownSize && headerBytes > *knownSize)
            fail(16, "header of " + std::to_string(headerBytes) + " bytes in a file of " + std::to_string(*knownSize));
        if (pending.size() < headerBytes) return false;

        std::uint32_t stored;
        std::memcpy(&stored, pending.data() + headerBytes - 4, 4);
        if (crc(pending.data(), headerBytes - 4) != stored) fail(headerBytes - 4, "header checksum (CRC-32) fails");

        std::size_t at = 24;
        const auto need = [&](std::size_t n) {
            if (at + n > headerBytes - 4) fail(at, "header ends inside a field (expected " + std::to_string(n) + " more bytes)");
        };
        const auto get = [&](auto& v) {
            need(sizeof v);
            std::memcpy(&v, pending.data() + at, sizeof v);
            at += sizeof v;
        };
        const auto getString = [&](std::string& s) {
            std::uint32_t n;
            get(n);
            if (n > kMaxName) fail(at - 4, "name of " + std::to_string(n) + " bytes (at most 4096)");
            need(n);
            s.assign(pending.data() + at, n);
            at += n;
        };
        std::uint32_t levels, fields;
        get(levels);
        get(fields);
        if (levels < 1 || levels > kMaxLevels) fail(24, "level count " + std::to_string(levels) + " outside [1, 64]");
        if (fields > kMaxFields) fail(28, "field count " + std::to_string(fields) + " outside [0, 1024]");
        HierarchyHeader h;
        h.version = version;
        h.headerBytes = headerBytes;
        for (std::uint32_t k = 0; k < levels; ++k) {
            const std::size_t where = at;
            std::uint64_t n;
            get(n);
            if (n == 0 || (k > 0 && n <= h.levelPoints.back()))
                fail(where, "level point counts must be positive and increase from the coarsest level");
            if (n > std::numeric_limits<std::uint32_t>::max()) fail(where, "more than 2^32 - 1 points");
            h.levelPoints.push_back(n);
        }
        for (int c = 0; c < 3; ++c) get(h.origin[c]);
        for (int c = 0; c < 3; ++c) get(h.bounds.min[c]);
        for (int c = 0; c < 3; ++c) get(h.bounds.max[c]);
        get(h.duplicatesMerged);
        for (std::uint32_t f = 0; f < fields; ++f) {
            HierarchyFieldInfo info;
            getString(info.name);
            getString(info.array);
            get(info.component);
            get(info.min);
            get(info.max);
            h.fields.push_back(std::move(info));
        }
        getString(h.sourceName);
        get(h.sourceBytes);
        get(h.sourceCrc32);
        std::uint32_t reserved;
        get(reserved);
        if (at != headerBytes - 4) fail(at, "header has " + std::to_string(headerBytes - 4 - at) + " unexpected bytes");
        if (!std::isfinite(h.origin.x) || !std::isfinite(h.origin.y) || !std::isfinite(h.origin.z))
            fail(24 + 8 * levels, "origin is not finite");
        if (knownSize && h.totalBytes() != *knownSize && h.totalBytes() < *knownSize)
            fail(*knownSize, "the file has " + std::to_string(*knownSize - h.totalBytes()) + " bytes after the last block");
        requireMemoryFor(h);
        header = std::move(h);
        values.assign(header.fields.size(), {});
        haveHeader = true;
        pending.erase(0, headerBytes);
        return true;
    }

    // Every level keeps its own Volume (a copy of the prefix; the finest takes the arrays), and the largest
    // block waits whole in `pending` before it is decoded: refuse a header whose levels cannot all be held,
    // naming the finest level's count.
    void requireMemoryFor(const HierarchyHeader& h) const {
        const std::uint64_t perPoint = 12 + 4 * std::uint64_t(h.fields.size());
        std::uint64_t needed = 0, largestBlock = 0;
        for (std::size_t k = 0; k < h.levelCount(); ++k) {
            needed = saturatingAdd(needed, saturatingMultiply(h.levelPoints[k], perPoint));
            largestBlock = std::max(largestBlock, h.blockBytes(k));
        }
        const std::uint64_t finest = h.levelPoints.back();
        const std::string what = "for " + std::to_string(h.levelCount()) + " levels of up to " + formatCount(finest) +
                                 " points with " + std::to_string(h.fields.size()) + " fields";
        if (auto shortfall = memoryShortfall(saturatingAdd(needed, largestBlock), what))
            fail(24 + 8 + 8 * (h.levelCount() - 1), *shortfall);
    }

    // Decodes the block at the front of `pending` when complete. Returns false while incomplete.
    bool parseBlock() {
        const std::size_t b = blocksDone;
        const std::uint64_t size = header.blockBytes(b);
        const std::uint64_t blockOffset = consumed - pending.size();
        if (pending.size() >= 16) {
            std::uint32_t index;
            std::uint64_t count;
            std::memcpy(&index, pending.data() + 4, 4);
            std::memcpy(&count, pending.data() + 8, 8);
            if (std::memcmp(pending.data(), kBlockMagic, 4) != 0) fail(blockOffset, "expected block " + std::to_string(b) + " (magic SLBK)");
            const std::uint64_t expected = header.levelPoints[b] - (b > 0 ? header.levelPoints[b - 1] : 0);
            if (index != b || count != expected)
                fail(blockOffset, "block " + std::to_string(index) + " of " + std::to_string(count) +
                                      " points where block " + std::to_string(b) + " of " +
                                      std::to_string(expected) + " points belongs");
        }
        if (pending.size() < size) return false;
        std::uint32_t stored;
        std::memcpy(&stored, pending.data() + size - 4, 4);
        if (crc(pending.data(), size - 4) != stored)
            fail(blockOffset + size - 4, "block " + std::to_string(b) + ", level " +
                                             levelName(b, header.levelCount()) + ": checksum (CRC-32) fails");
        const std::size_t count = header.levelPoints[b] - (b > 0 ? header.levelPoints[b - 1] : 0);
        const char* data = pending.data() + 16;
        const std::size_t before = positions.size();
        positions.resize(before + count);
        std::memcpy(positions.data() + before, data, count * sizeof(glm::vec3));
        data += count * sizeof(glm::vec3);
        for (std::size_t f = 0; f < values.size(); ++f) {
            values[f].resize(before + count);
            std::memcpy(values[f].data() + before, data, count * sizeof(float));
            data += count * sizeof(float);
        }
        for (std::size_t i = before; i < positions.size(); ++i) {
            const glm::vec3& p = positions[i];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                fail(blockOffset + 16 + (i - before) * 12, "point with a non-finite coordinate");
        }
        pending.erase(0, size);
        ++blocksDone;
        levels.push_back(makeLevel());
        return true;
    }

    // A level's own Volume: a copy of the arrays so far, or, for the finest level, the arrays themselves.
    std::shared_ptr<const Volume> makeLevel() {
        const bool last = blocksDone == header.levelCount();
        auto v = std::make_shared<Volume>();
        v->sourcePath = source;
        v->format = "Slabcast hierarchy (.slabh) level " + levelName(blocksDone - 1, header.levelCount());
        v->setRelativePositions(header.origin, last ? std::move(positions) : positions, header.bounds);
        for (std::size_t f = 0; f < values.size(); ++f)
            v->addField(header.fields[f].name, last ? std::move(values[f]) : values[f], header.fields[f].array,
                        header.fields[f].component);
        v->finalize(false);
        return v;
    }
};

HierarchyStreamReader::HierarchyStreamReader(std::string source, std::optional<std::uint64_t> knownSize)
    : m_impl(std::make_unique<Impl>()) {
    m_impl->source = std::move(source);
    m_impl->knownSize = knownSize;
}

HierarchyStreamReader::~HierarchyStreamReader() = default;

std::size_t HierarchyStreamReader::feed(std::span<const std::byte> bytes) {
    Impl& d = *m_impl;
    if (d.haveHeader && d.blocksDone == d.header.levelCount() && !bytes.empty())
        d.fail(d.consumed, "data after the last block");
    d.pending.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    d.consumed += bytes.size();
    const std::size_t before = d.blocksDone;
    if (!d.haveHeader && !d.parseHeader()) return 0;
    while (d.blocksDone < d.header.levelCount() && d.parseBlock()) {
    }
    if (d.blocksDone == d.header.levelCount() && !d.pending.empty())
        d.fail(d.consumed - d.pending.size(), "data after the last block");
    return d.blocksDone - before;
}

bool HierarchyStreamReader::hasHeader() const { return m_impl->haveHeader; }
const HierarchyHeader& HierarchyStreamReader::header() const { return m_impl->header; }
std::size_t HierarchyStreamReader::levelsComplete() const { return m_impl->blocksDone; }
bool HierarchyStreamReader::complete() const {
    return m_impl->haveHeader && m_impl->blocksDone == m_impl->header.levelCount();
}
std::uint64_t HierarchyStreamReader::bytesConsumed() const { return m_impl->consumed; }

std::shared_ptr<const Volume> HierarchyStreamReader::level(std::size_t coarseIndex) const {
    if (coarseIndex >= m_impl->levels.size())
        throw RangeError("hierarchy level " + std::to_string(coarseIndex) + " (coarsest first) outside the " +
                         std::to_string(m_impl->levels.size()) + " complete levels");
    return m_impl->levels[coarseIndex];
}

std::string HierarchyStreamReader::finish() {
    const Impl& d = *m_impl;
    if (!d.haveHeader) d.fail(d.consumed, "the file ends inside the header: nothing to show");
    if (d.blocksDone == 0) d.fail(d.consumed, "the file ends before the first (coarsest) level is complete");
    if (complete()) return {};
    std::string missing;
    for (std::size_t b = d.blocksDone; b < d.header.levelCount(); ++b)
        missing += (missing.empty() ? "" : ", ") + levelName(b, d.header.levelCount());
    return d.source + ": truncated after " + std::to_string(d.consumed) + " of " +
           std::to_string(d.header.totalBytes()) + " bytes; levels " + missing + " are missing";
}

Hierarchy HierarchyStreamReader::hierarchy() const {
    std::vector<std::shared_ptr<const Volume>> finestFirst(m_impl->levels.rbegin(), m_impl->levels.rend());
    Hierarchy h = hierarchyFromLevels(std::move(finestFirst));
    h.duplicatesMerged = m_impl->haveHeader ? m_impl->header.duplicatesMerged : 0;
    return h;
}

Hierarchy readHierarchy(const std::filesystem::path& path,
                        const std::function<void(std::size_t, const std::shared_ptr<const Volume>&)>& onLevel) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw IoError(path, "cannot read it: " + ec.message());
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path, "cannot open it");
    HierarchyStreamReader reader(path.string(), size);
    std::vector<std::byte> chunk(std::size_t{4} << 20);
    while (in) {
        in.read(reinterpret_cast<char*>(chunk.data()), std::streamsize(chunk.size()));
        const auto got = std::size_t(in.gcount());
        if (got == 0) break;
        const std::size_t before = reader.levelsComplete();
        reader.feed({chunk.data(), got});
        if (onLevel)
            for (std::size_t b = before; b < reader.levelsComplete(); ++b)
                onLevel(b, reader.level(b));
    }
    const std::string warning = reader.finish();
    Hierarchy h = reader.hierarchy();
    if (!warning.empty()) h.warnings.push_back(warning);
    return h;
}

bool looksLikeHierarchy(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    return in.gcount() == 8 && std::memcmp(magic, kMagic, 8) == 0;
}

std::uint32_t fileCrc32(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path, "cannot open it");
    std::vector<char> chunk(std::size_t{4} << 20);
    std::uint32_t c = 0;
    while (in) {
        in.read(chunk.data(), std::streamsize(chunk.size()));
        const auto got = std::size_t(in.gcount());
        if (got == 0) break;
        c = crc(chunk.data(), got, c);
    }
    return c;
}

} // namespace slabcast
