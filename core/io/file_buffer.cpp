// SPDX-License-Identifier: BSD-3-Clause
#include "io/file_buffer.h"

#include "data/memory_budget.h"

#include <cerrno>
#include <cstdio>
#include <memory>
#include <system_error>

namespace slabcast {

namespace {
std::function<void(const std::filesystem::path&, std::size_t)> g_readHook; // tests only
} // namespace

void setFileReadHookForTesting(std::function<void(const std::filesystem::path&, std::size_t)> hook) {
    g_readHook = std::move(hook);
}

FileBuffer FileBuffer::read(const std::filesystem::path& path) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) throw IoError(path, "no such file");
    if (std::filesystem::is_directory(status)) throw IoError(path, "is a directory, expected a file");
    if (!std::filesystem::is_regular_file(status)) throw IoError(path, "is not a regular file");

    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f) throw IoError(path, std::string("cannot open: ") + std::generic_category().message(errno));

    FileBuffer buffer;
    buffer.m_path = path;
    // Read in chunks rather than trusting the size reported up front: the file may change while we read.
    std::vector<std::byte>& bytes = buffer.m_bytes;
    const auto expected = std::filesystem::file_size(path, ec);
    if (!ec) {
        if (auto shortfall = memoryShortfall(expected, "to read the file")) throw IoError(path, *shortfall);
        bytes.reserve(static_cast<std::size_t>(expected));
    }
    std::byte chunk[1 << 16];
    for (;;) {
        const std::size_t n = std::fread(chunk, 1, sizeof(chunk), f.get());
        bytes.insert(bytes.end(), chunk, chunk + n);
        if (n < sizeof(chunk)) break;
        if (g_readHook) g_readHook(path, bytes.size());
    }
    if (std::ferror(f.get()))
        throw IoError::atByte(path, bytes.size(), std::string("read failed: ") + std::generic_category().message(errno));
    return buffer;
}

FileBuffer FileBuffer::fromBytes(std::filesystem::path path, std::vector<std::byte> bytes) {
    FileBuffer buffer;
    buffer.m_path = std::move(path);
    buffer.m_bytes = std::move(bytes);
    return buffer;
}

void ByteCursor::seek(std::size_t offset) {
    if (offset > m_data.size())
        fail("cannot seek to byte " + std::to_string(m_base + offset) + ", the data ends at byte " +
             std::to_string(m_base + m_data.size()));
    m_offset = offset;
}

void ByteCursor::require(std::uint64_t count, std::size_t elementSize, std::string_view what) const {
    const std::uint64_t left = remaining();
    if (elementSize != 0 && count > left / elementSize) {
        std::string need = count > (std::uint64_t(-1) / elementSize) ? std::string("more than 2^64")
                                                                       : std::to_string(count * elementSize);
        fail("expected " + std::string(what) + " (" + need + " bytes), but only " + std::to_string(left) +
             " bytes remain");
    }
}

std::span<const std::byte> ByteCursor::take(std::size_t bytes, std::string_view what) {
    require(bytes, 1, what);
    auto out = m_data.subspan(m_offset, bytes);
    m_offset += bytes;
    return out;
}

void ByteCursor::fail(const std::string& message) const {
    throw IoError::atByte(m_file->path(), fileOffset(), message);
}

} // namespace slabcast
