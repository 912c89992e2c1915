// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/error.h"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace slabcast {

/// A whole file in memory. Reading names the path in every error: missing, a directory, unreadable.
class FileBuffer {
public:
    /// Reads the file. Throws IoError when it does not exist, is not a regular file or cannot be read.
    static FileBuffer read(const std::filesystem::path& path);
    /// Wraps bytes that came from elsewhere (tests, a network transfer); `path` names them in errors.
    static FileBuffer fromBytes(std::filesystem::path path, std::vector<std::byte> bytes);

    const std::filesystem::path& path() const { return m_path; }
    std::span<const std::byte> bytes() const { return m_bytes; }
    std::string_view text() const { return {reinterpret_cast<const char*>(m_bytes.data()), m_bytes.size()}; }
    std::size_t size() const { return m_bytes.size(); }
    bool empty() const { return m_bytes.empty(); }

private:
    std::filesystem::path m_path;
    std::vector<std::byte> m_bytes;
};

/// For tests only: `hook(path, bytesSoFar)` runs on the reading thread after each chunk (64 KiB) that
/// FileBuffer::read takes from a file, so that a test can change the file at a chosen point inside a read
/// instead of racing it. An empty function (the default) removes it. Set it only while no read is running.
void setFileReadHookForTesting(std::function<void(const std::filesystem::path&, std::size_t)> hook);

/// Reverses the bytes of a trivially copyable value.
template <class T> T byteSwapped(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
    std::memcpy(&value, raw, sizeof(T));
    return value;
}

/// Bounds-checked reading of binary values from a FileBuffer (or a sub-range of it) in a chosen byte order.
/// Every failure throws IoError naming the file and the absolute byte offset.
class ByteCursor {
public:
    ByteCursor(const FileBuffer& file, std::size_t offset = 0, std::endian order = std::endian::little)
        : m_file(&file), m_data(file.bytes()), m_offset(offset), m_order(order) {}
    /// A cursor over `data`, a range that starts at byte `base` of `file` (for decoded blocks use base 0
    /// and describe the block in `context`).
    ByteCursor(const FileBuffer& file, std::span<const std::byte> data, std::size_t base, std::endian order)
        : m_file(&file), m_data(data), m_base(base), m_order(order) {}

    std::size_t offset() const { return m_offset; }          ///< within the cursor's range
    std::size_t fileOffset() const { return m_base + m_offset; } ///< absolute, for messages
    std::size_t remaining() const { return m_data.size() - m_offset; }
    bool atEnd() const { return m_offset >= m_data.size(); }
    std::endian order() const { return m_order; }
    void setOrder(std::endian order) { m_order = order; }
    void seek(std::size_t offset);

    /// Throws unless `count` elements of `elementSize` bytes remain; `what` says what was expected. Use it
    /// before allocating for a count a header claims.
    void require(std::uint64_t count, std::size_t elementSize, std::string_view what) const;

    template <class T> T read(std::string_view what = {}) {
        static_assert(std::is_arithmetic_v<T>);
        require(1, sizeof(T), what.empty() ? std::string_view("a value") : what);
        T value;
        std::memcpy(&value, m_data.data() + m_offset, sizeof(T));
        m_offset += sizeof(T);
        return m_order == std::endian::native ? value : byteSwapped(value);
    }

    /// Reads `count` values of type T, converted to Out.
    template <class T, class Out> void readArray(std::span<Out> out, std::string_view what) {
        require(out.size(), sizeof(T), what);
        const std::byte* p = m_data.data() + m_offset;
        for (std::size_t i = 0; i < out.size(); ++i, p += sizeof(T)) {
            T value;
            std::memcpy(&value, p, sizeof(T));
            if (m_order != std::endian::native) value = byteSwapped(value);
            out[i] = static_cast<Out>(value);
        }
        m_offset += out.size() * sizeof(T);
    }

    std::span<const std::byte> take(std::size_t bytes, std::string_view what);
    void skip(std::size_t bytes, std::string_view what) { (void)take(bytes, what); }

    [[noreturn]] void fail(const std::string& message) const;
    const std::filesystem::path& path() const { return m_file->path(); }

private:
    const FileBuffer* m_file;
    std::span<const std::byte> m_data;
    std::size_t m_base = 0;
    std::size_t m_offset = 0;
    std::endian m_order;
};

} // namespace slabcast
