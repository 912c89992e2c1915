// SPDX-License-Identifier: BSD-3-Clause
#include "data/memory_budget.h"

#include "data/error.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace slabcast {

void tuneAllocatorForLongSessions() {
#if defined(__GLIBC__)
    mallopt(M_MMAP_THRESHOLD, 256 * 1024);
    mallopt(M_ARENA_MAX, 2);
#endif
}

namespace {

constexpr std::uint64_t kUnlimited = std::numeric_limits<std::uint64_t>::max();

std::atomic<bool> g_testLimitSet{false};
std::atomic<std::uint64_t> g_testLimit{0};

std::optional<std::string> readSmallFile(const std::string& path) {
    std::ifstream in(path);
    if (!in) return std::nullopt;
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::optional<std::uint64_t> parseNumber(std::string_view text) {
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
    std::uint64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end == text.data()) return std::nullopt;
    return value;
}

std::optional<std::uint64_t> readNumberFile(const std::string& path) {
    const auto text = readSmallFile(path);
    return text ? parseNumber(*text) : std::nullopt;
}

// The value of `key` in a "key value" or "Key: value" listing (/proc/meminfo, memory.stat).
std::optional<std::uint64_t> keyedValue(std::string_view text, std::string_view key) {
    std::size_t at = 0;
    while (at < text.size()) {
        const std::size_t nl = std::min(text.find('\n', at), text.size());
        std::string_view line = text.substr(at, nl - at);
        at = nl + 1;
        if (line.starts_with(key) && line.size() > key.size() && (line[key.size()] == ' ' || line[key.size()] == ':'))
            return parseNumber(line.substr(key.size() + 1));
    }
    return std::nullopt;
}

std::uint64_t memAvailable() {
    const auto text = readSmallFile("/proc/meminfo");
    if (!text) return kUnlimited;
    const auto kb = keyedValue(*text, "MemAvailable");
    return kb ? saturatingMultiply(*kb, 1024) : kUnlimited;
}

// The cgroup paths of this process: v2 ("0::/path") and v1's memory controller ("4:memory:/path").
void cgroupPaths(std::string& v2, std::string& v1) {
    const auto text = readSmallFile("/proc/self/cgroup");
    if (!text) return;
    std::istringstream in(*text);
    std::string line;
    while (std::getline(in, line)) {
        const auto c1 = line.find(':');
        const auto c2 = c1 == std::string::npos ? std::string::npos : line.find(':', c1 + 1);
        if (c2 == std::string::npos) continue;
        const std::string controllers = line.substr(c1 + 1, c2 - c1 - 1);
        const std::string path = line.substr(c2 + 1);
        if (line.compare(0, c1, "0") == 0 && controllers.empty()) v2 = path;
        else if (("," + controllers + ",").find(",memory,") != std::string::npos) v1 = path;
    }
}

// The least headroom (limit - usage, with the inactive page cache counted as free, since the kernel reclaims
// it before refusing) over the cgroup directory of the path and its ancestors up to the mount. In a container
// the path may not exist under the mount; the mount's own files are then the container's.
std::uint64_t cgroupHeadroom(const std::string& mount, std::string path, const char* limitFile,
                             const char* usageFile, const char* inactiveKey) {
    std::uint64_t best = kUnlimited;
    for (;;) {
        const std::string dir = mount + (path == "/" ? std::string() : path);
        const auto limitText = readSmallFile(dir + "/" + limitFile);
        const auto limit = limitText ? parseNumber(*limitText) : std::nullopt; // "max": none
        // v1 writes "no limit" as a page-rounded 2^63 - 1.
        if (limit && *limit < (std::uint64_t{1} << 62)) {
            std::uint64_t usage = readNumberFile(dir + "/" + usageFile).value_or(0);
            if (const auto stat = readSmallFile(dir + "/memory.stat"))
                if (const auto inactive = keyedValue(*stat, inactiveKey))
                    usage -= std::min(usage, *inactive);
            best = std::min(best, *limit > usage ? *limit - usage : 0);
        }
        if (path.empty() || path == "/") break;
        const auto slash = path.find_last_of('/');
        path = slash == 0 || slash == std::string::npos ? "/" : path.substr(0, slash);
    }
    return best;
}

// Headroom below a resource limit, given the pages the limit already counts.
std::uint64_t rlimitHeadroom(int resource, std::uint64_t usedBytes) {
    rlimit r{};
    if (getrlimit(resource, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return kUnlimited;
    return r.rlim_cur > usedBytes ? r.rlim_cur - usedBytes : 0;
}

} // namespace

std::uint64_t saturatingMultiply(std::uint64_t a, std::uint64_t b) {
    if (a != 0 && b > kUnlimited / a) return kUnlimited;
    return a * b;
}

std::uint64_t saturatingAdd(std::uint64_t a, std::uint64_t b) { return b > kUnlimited - a ? kUnlimited : a + b; }

AvailableMemory availableMemory() {
    if (g_testLimitSet.load()) return {g_testLimit.load(), "test limit"};
    AvailableMemory m{memAvailable(), ""};
    const auto consider = [&](std::uint64_t bytes, const char* name) {
        if (bytes < m.bytes) m = {bytes, name};
    };
    std::string v2, v1;
    cgroupPaths(v2, v1);
    if (!v2.empty())
        consider(cgroupHeadroom("/sys/fs/cgroup", v2, "memory.max", "memory.current", "inactive_file"),
                 "cgroup memory.max");
    if (!v1.empty())
        consider(cgroupHeadroom("/sys/fs/cgroup/memory", v1, "memory.limit_in_bytes", "memory.usage_in_bytes",
                                "total_inactive_file"),
                 "cgroup memory limit");
    // /proc/self/statm: size (all mappings, what RLIMIT_AS counts) ... data (data + stack, close to what
    // RLIMIT_DATA counts), in pages.
    if (const auto statm = readSmallFile("/proc/self/statm")) {
        std::istringstream in(*statm);
        std::uint64_t size = 0, resident = 0, shared = 0, text = 0, lib = 0, data = 0;
        if (in >> size >> resident >> shared >> text >> lib >> data) {
            const auto page = static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
            consider(rlimitHeadroom(RLIMIT_AS, size * page), "address-space limit");
            consider(rlimitHeadroom(RLIMIT_DATA, data * page), "data-segment limit");
        }
    }
    return m;
}

void setAvailableMemoryForTesting(std::optional<std::uint64_t> bytes) {
    g_testLimit.store(bytes.value_or(0));
    g_testLimitSet.store(bytes.has_value());
}

std::string formatBytes(std::uint64_t bytes) {
    if (bytes < 1024) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
    static constexpr const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double value = double(bytes) / 1024.0;
    int unit = 0;
    while (value >= 1023.95 && unit < 5) {
        value /= 1024.0;
        ++unit;
    }
    char text[32];
    std::snprintf(text, sizeof text, "%.1f %s", value, kUnits[unit]);
    return text;
}

std::string formatCount(std::uint64_t count) {
    const std::string digits = std::to_string(count);
    std::string out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

std::optional<std::string> memoryShortfall(std::uint64_t neededBytes, std::string_view what) {
    // Small needs skip the /proc and /sys reads, so that small files (and fuzzers' inputs) pay nothing; an
    // allocation this small that still fails is caught as bad_alloc. The test hook checks every size.
    constexpr std::uint64_t kAlwaysFits = std::uint64_t{16} << 20;
    if (neededBytes <= kAlwaysFits && !g_testLimitSet.load()) return std::nullopt;
    const AvailableMemory available = availableMemory();
    if (neededBytes <= available.bytes) return std::nullopt;
    std::string message = "not enough memory " + std::string(what) + ": " + formatBytes(neededBytes) +
                          " needed, " + formatBytes(available.bytes) + " available";
    if (!available.limitedBy.empty()) message += " (" + available.limitedBy + ")";
    return message;
}

void requireMemory(std::uint64_t neededBytes, std::string_view what) {
    if (auto message = memoryShortfall(neededBytes, what)) throw Error(*message);
}

std::uint64_t pointMemoryBytes(std::uint64_t points, std::uint64_t fields) {
    return saturatingMultiply(points, saturatingAdd(36, saturatingMultiply(fields, 4)));
}

std::optional<std::string> pointMemoryShortfall(std::uint64_t points, std::int64_t fields) {
    const std::uint64_t f = fields < 0 ? 0 : std::uint64_t(fields);
    std::string what = "for " + formatCount(points) + (points == 1 ? " point" : " points");
    if (fields >= 0) what += " with " + formatCount(f) + (f == 1 ? " field" : " fields");
    return memoryShortfall(pointMemoryBytes(points, f), what);
}

} // namespace slabcast
