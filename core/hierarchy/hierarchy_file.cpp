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
constexpr unsigned char kBoundaryMagic[4] = {'S', 'L', 'B', 'S'};
constexpr std::uint32_t kByteOrderMark = 0x01020304;
constexpr std::uint32_t kMaxLevels = 64;
constexpr std::uint32_t kMaxFields = 1024;
constexpr std::uint32_t kMaxName = 4096;
constexpr std::uint64_t kMaxHeaderBytes = 16u << 20;
constexpr std::uint64_t kBlockFraming = 4 + 4 + 8 + 4; // magic, index, count, CRC
// The boundary-surface block: magic, source, origin, vertex and triangle counts, three counters; then the
// vertices and the triangles; then the CRC.
constexpr std::uint64_t kBoundaryFixed = 4 + 4 + 24 + 8 + 8 + 3 * 8;
constexpr std::uint64_t kBoundaryFraming = kBoundaryFixed + 4;
constexpr std::uint32_t kMaxBoundarySource = std::uint32_t(BoundarySurface::Source::ConcaveHull);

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

std::uint64_t HierarchyHeader::blockOffset(std::size_t b) const {
    std::uint64_t offset = headerBytes + boundaryBytes;
    for (std::size_t k = 0; k < b; ++k)
        offset += blockBytes(k);
    return offset;
}

std::uint64_t HierarchyHeader::totalBytes() const {
    return blockOffset(levelPoints.size());
}

std::string hierarchyBytes(const Hierarchy& h, const HierarchySource& source) {
    if (!h.isValid()) throw Error("hierarchyBytes: the hierarchy is not a chain of prefixes");
    const BoundarySurface none;
    const BoundarySurface& surface = h.boundary ? *h.boundary : none;
    if (surface.triangles.size() % 3 != 0 ||
        surface.positions.size() > std::numeric_limits<std::uint32_t>::max() ||
        std::any_of(surface.triangles.begin(), surface.triangles.end(),
                    [&](std::uint32_t i) { return i >= surface.positions.size(); }))
        throw Error(
            "hierarchyBytes: the boundary surface's triangles are not indices of its vertices in threes");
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

    // The boundary surface, before the levels: a viewer draws the coarsest level with the data's shape.
    const std::size_t surfaceStart = w.bytes.size();
    w.putRaw(kBoundaryMagic, sizeof kBoundaryMagic);
    w.put(std::uint32_t(surface.source));
    for (int c = 0; c < 3; ++c)
        w.put(surface.origin[c]);
    w.put(std::uint64_t(surface.positions.size()));
    w.put(std::uint64_t(surface.triangleCount()));
    w.put(std::uint64_t(surface.quadFaces));
    w.put(std::uint64_t(surface.duplicateCells));
    w.put(std::uint64_t(surface.degenerateFaces));
    w.putRaw(surface.positions.data(), surface.positions.size() * sizeof(glm::vec3));
    w.putRaw(surface.triangles.data(), surface.triangles.size() * sizeof(std::uint32_t));
    w.put(crc(w.bytes.data() + surfaceStart, w.bytes.size() - surfaceStart));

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
    bool headerParsed = false;   ///< the header proper
    bool haveHeader = false;     ///< the header and (version 2) the boundary block's counts: hasHeader()
    bool boundaryDone = false;   ///< the boundary block is complete, or there is none (version 1)
    HierarchyHeader header;
    std::shared_ptr<const BoundarySurface> boundary;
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
        // Version 2's total is known with the surface block's counts (parseBoundary checks it there).
        if (version == 1) requireNoTrailingBytes(h);
        if (auto shortfall = memoryShortfall(levelMemoryBytes(h), "for " + levelsWhat(h)))
            fail(24 + 8 + 8 * (h.levelCount() - 1), *shortfall);
        header = std::move(h);
        values.assign(header.fields.size(), {});
        headerParsed = true;
        haveHeader = boundaryDone = version == 1;
        pending.erase(0, headerBytes);
        return true;
    }

    // A file longer than its header (and surface) say is refused at once; a shorter one is truncated, which
    // finish() reports.
    void requireNoTrailingBytes(const HierarchyHeader& h) const {
        if (knownSize && h.totalBytes() < *knownSize)
            fail(*knownSize, "the file has " + std::to_string(*knownSize - h.totalBytes()) +
                                 " bytes after the last block");
    }

    // Every level keeps its own Volume (a copy of the prefix; the finest takes the arrays), and the largest
    // block waits whole in `pending` before it is decoded: a header whose levels cannot all be held is
    // refused, naming the finest level's count.
    static std::uint64_t levelMemoryBytes(const HierarchyHeader& h) {
        const std::uint64_t perPoint = 12 + 4 * std::uint64_t(h.fields.size());
        std::uint64_t needed = 0, largestBlock = 0;
        for (std::size_t k = 0; k < h.levelCount(); ++k) {
            needed = saturatingAdd(needed, saturatingMultiply(h.levelPoints[k], perPoint));
            largestBlock = std::max(largestBlock, h.blockBytes(k));
        }
        return saturatingAdd(needed, largestBlock);
    }
    static std::string levelsWhat(const HierarchyHeader& h) {
        return std::to_string(h.levelCount()) + " levels of up to " + formatCount(h.levelPoints.back()) +
               " points with " + std::to_string(h.fields.size()) + " fields";
    }

    // The boundary-surface block (version 2) at the front of `pending`: its counts as soon as its fixed part
    // is in (checked against the file and the memory before anything of their size is allocated), its data
    // when complete. Returns false while incomplete.
    bool parseBoundary() {
        const std::uint64_t blockOffset = consumed - pending.size();
        if (!haveHeader) {
            if (pending.size() >= 4 && std::memcmp(pending.data(), kBoundaryMagic, 4) != 0)
                fail(blockOffset, "expected the boundary-surface block (magic SLBS)");
            if (pending.size() < kBoundaryFixed) return false;
            std::uint32_t source;
            glm::dvec3 origin;
            std::uint64_t vertices, triangles;
            std::memcpy(&source, pending.data() + 4, 4);
            std::memcpy(&origin, pending.data() + 8, 24);
            std::memcpy(&vertices, pending.data() + 32, 8);
            std::memcpy(&triangles, pending.data() + 40, 8);
            if (source > kMaxBoundarySource)
                fail(blockOffset + 4, "boundary-surface source " + std::to_string(source) +
                                          " is not 0 (none), 1 (cells), 2 (convex hull), 3 (no volume) or 4 (concave hull)");
            if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.z))
                fail(blockOffset + 8, "boundary-surface origin is not finite");
            if ((source == 0 || source == 3) && (vertices != 0 || triangles != 0))
                fail(blockOffset + 32, std::string("boundary surface of source ") + (source == 0 ? "none" : "no volume") +
                                           " with " + formatCount(vertices) +
                                           " vertices and " + formatCount(triangles) +
                                           " triangles (expected none)");
            if (vertices > std::numeric_limits<std::uint32_t>::max())
                fail(blockOffset + 32, "boundary surface of " + formatCount(vertices) +
                                           " vertices (at most 2^32 - 1: its indices are u32)");
            const std::uint64_t dataBytes =
                saturatingAdd(saturatingMultiply(vertices, 12), saturatingMultiply(triangles, 12));
            const std::uint64_t size = saturatingAdd(kBoundaryFraming, dataBytes);
            const std::string counts =
                formatCount(vertices) + " vertices and " + formatCount(triangles) + " triangles";
            if (knownSize && saturatingAdd(blockOffset, size) > *knownSize)
                fail(blockOffset + 32, "boundary surface of " + counts + " needs " + std::to_string(size) +
                                           " bytes; the file has " +
                                           std::to_string(*knownSize - blockOffset) + " after the header");
            // While the block is decoded it waits whole in `pending` beside the surface's arrays; the levels
            // come after it is freed, beside the arrays.
            if (auto shortfall =
                    memoryShortfall(saturatingAdd(dataBytes, std::max(size, levelMemoryBytes(header))),
                                    "for the boundary surface (" + counts + ") and " + levelsWhat(header)))
                fail(blockOffset + 32, *shortfall);
            header.boundaryBytes = size;
            header.boundaryVertices = vertices;
            header.boundaryTriangles = triangles;
            requireNoTrailingBytes(header);
            haveHeader = true;
        }
        if (pending.size() < header.boundaryBytes) return false;
        const std::uint64_t size = header.boundaryBytes;
        std::uint32_t stored;
        std::memcpy(&stored, pending.data() + size - 4, 4);
        if (crc(pending.data(), size - 4) != stored)
            fail(blockOffset + size - 4, "boundary-surface block: checksum (CRC-32) fails");
        auto surface = std::make_shared<BoundarySurface>();
        std::uint32_t source;
        std::uint64_t counters[3];
        std::memcpy(&source, pending.data() + 4, 4);
        std::memcpy(&surface->origin, pending.data() + 8, 24);
        std::memcpy(counters, pending.data() + 48, 24);
        surface->source = BoundarySurface::Source(source);
        surface->quadFaces = std::size_t(counters[0]);
        surface->duplicateCells = std::size_t(counters[1]);
        surface->degenerateFaces = std::size_t(counters[2]);
        const std::size_t vertices = std::size_t(header.boundaryVertices);
        const std::size_t indices = 3 * std::size_t(header.boundaryTriangles);
        const char* data = pending.data() + kBoundaryFixed;
        // An empty surface has no storage to copy into (memcpy to a null pointer is undefined even for 0 bytes).
        surface->positions.resize(vertices);
        if (vertices > 0) std::memcpy(surface->positions.data(), data, vertices * sizeof(glm::vec3));
        surface->triangles.resize(indices);
        if (indices > 0)
            std::memcpy(surface->triangles.data(), data + vertices * sizeof(glm::vec3), indices * sizeof(std::uint32_t));
        for (std::size_t i = 0; i < vertices; ++i) {
            const glm::vec3& p = surface->positions[i];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                fail(blockOffset + kBoundaryFixed + 12 * i,
                     "boundary-surface vertex " + std::to_string(i) + " with a non-finite coordinate");
        }
        const std::uint64_t indicesAt = blockOffset + kBoundaryFixed + 12 * std::uint64_t(vertices);
        for (std::size_t i = 0; i < indices; ++i)
            if (surface->triangles[i] >= vertices)
                fail(indicesAt + 4 * i, "boundary-surface triangle " + std::to_string(i / 3) +
                                            ": vertex index " + std::to_string(surface->triangles[i]) +
                                            " outside the " + formatCount(vertices) + " vertices");
        boundary = std::move(surface);
        boundaryDone = true;
        pending.erase(0, size);
        return true;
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
    if (!d.headerParsed && !d.parseHeader()) return 0;
    if (!d.boundaryDone && !d.parseBoundary()) return 0;
    while (d.blocksDone < d.header.levelCount() && d.parseBlock()) {
    }
    if (d.blocksDone == d.header.levelCount() && !d.pending.empty())
        d.fail(d.consumed - d.pending.size(), "data after the last block");
    return d.blocksDone - before;
}

bool HierarchyStreamReader::hasHeader() const { return m_impl->haveHeader; }
bool HierarchyStreamReader::hasBoundary() const {
    return m_impl->boundary != nullptr;
}
std::shared_ptr<const BoundarySurface> HierarchyStreamReader::boundary() const {
    return m_impl->boundary;
}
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
    if (!d.headerParsed) d.fail(d.consumed, "the file ends inside the header: nothing to show");
    if (!d.boundaryDone)
        d.fail(d.consumed,
               "the file ends inside the boundary-surface block, before the first level: nothing to show");
    if (d.blocksDone == 0) d.fail(d.consumed, "the file ends before the first (coarsest) level is complete");
    if (complete()) return {};
    std::string missing;
    for (std::size_t b = d.blocksDone; b < d.header.levelCount(); ++b)
        missing += (missing.empty() ? "" : ", ") + levelName(b, d.header.levelCount());
    return d.source + ": truncated after " + std::to_string(d.consumed) + " of " +
           std::to_string(d.header.totalBytes()) + " bytes; " +
           (d.header.levelCount() - d.blocksDone == 1 ? "level " + missing + " is" : "levels " + missing + " are") +
           " missing";
}

Hierarchy HierarchyStreamReader::hierarchy() const {
    std::vector<std::shared_ptr<const Volume>> finestFirst(m_impl->levels.rbegin(), m_impl->levels.rend());
    Hierarchy h = hierarchyFromLevels(std::move(finestFirst));
    h.duplicatesMerged = m_impl->haveHeader ? m_impl->header.duplicatesMerged : 0;
    if (m_impl->haveHeader && m_impl->header.levelCount() > m_impl->levels.size())
        h.missingFinest = m_impl->header.levelCount() - m_impl->levels.size();
    h.boundary = m_impl->boundary;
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
