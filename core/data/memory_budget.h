// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace slabcast {

/// What the process may still allocate, and which limit says so.
struct AvailableMemory {
    std::uint64_t bytes = 0;
    /// "" for the system's MemAvailable; otherwise the limit that is lower: "cgroup memory.max",
    /// "address-space limit", "data-segment limit" or "test limit".
    std::string limitedBy;
};

/// The memory an allocation may use now: the minimum of /proc/meminfo's MemAvailable, the cgroup's limit less
/// its usage (v2 memory.max - memory.current, or v1 memory.limit_in_bytes - memory.usage_in_bytes, when a
/// limit is set) and the headroom below RLIMIT_AS and RLIMIT_DATA. Reads a few small /proc and /sys files
/// (tens of microseconds): call it once per file, build or export, not per value. A source that cannot be
/// read is ignored; when none can, the result is unlimited (UINT64_MAX).
AvailableMemory availableMemory();

/// Replaces availableMemory() by `bytes` until called with nullopt. For tests only (the core and widget tests
/// use it to refuse real files under a tiny limit); not thread-safe against concurrent checks.
void setAvailableMemoryForTesting(std::optional<std::uint64_t> bytes);

/// "512 bytes", "3.2 KiB", "24.0 GiB", "14.6 TiB" (binary units, one decimal).
std::string formatBytes(std::uint64_t bytes);
/// "1,000,000,000".
std::string formatCount(std::uint64_t count);

/// nullopt when `neededBytes` fit in availableMemory(); otherwise "not enough memory WHAT: NEEDED needed,
/// AVAILABLE available" (with the limit in parentheses when it is not MemAvailable). `what` continues the
/// sentence: "for 1,000 points with 5 fields", "to read the file". Needs up to 16 MiB are taken as fitting
/// without reading anything (unless the test hook is set), so the check costs nothing for small inputs.
std::optional<std::string> memoryShortfall(std::uint64_t neededBytes, std::string_view what);
/// Throws Error with memoryShortfall()'s message when `neededBytes` do not fit.
void requireMemory(std::uint64_t neededBytes, std::string_view what);

/// Bytes that reading `points` points with `fields` scalar fields needs at least: what the Volume keeps (float
/// positions and values, 12 + 4 x fields bytes a point) plus the double coordinates every reader decodes them
/// from (24 bytes a point). A lower bound: refusing on it never refuses a file that would have fitted.
std::uint64_t pointMemoryBytes(std::uint64_t points, std::uint64_t fields);
/// memoryShortfall(pointMemoryBytes(points, fields), "for N points with F fields"); `fields` < 0 when a reader
/// does not know them yet (then counted as none, and not named).
std::optional<std::string> pointMemoryShortfall(std::uint64_t points, std::int64_t fields = -1);

/// Sets the C library's allocator up for hours of viewing (glibc; nothing elsewhere). Called once, first thing
/// in main(), before any thread starts (process-wide). Two settings, both measured by the soak
/// (tests/bench/soak_bench, README "Reliability"): blocks from 256 KiB up are mapped and unmapped on their
/// own (glibc otherwise raises that threshold to the largest block freed, so a large level's meshes move into
/// the heap, where small allocations pin their pages), and at most two malloc arenas (each worker thread would
/// otherwise get its own, which keeps its freed pages: the resident memory grew 12% over 10,000 frames with
/// the heap in use flat).
void tuneAllocatorForLongSessions();

/// a x b, or UINT64_MAX when that overflows (needed sizes from headers may be absurd).
std::uint64_t saturatingMultiply(std::uint64_t a, std::uint64_t b);
std::uint64_t saturatingAdd(std::uint64_t a, std::uint64_t b);

} // namespace slabcast
