// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"

namespace slabcast {

IoError::IoError(const std::filesystem::path& path, const std::string& message)
    : Error(path.string() + ": " + message), m_path(path) {}

IoError::IoError(const std::filesystem::path& path, std::string fullMessage, int)
    : Error(std::move(fullMessage)), m_path(path) {}

IoError IoError::atByte(const std::filesystem::path& path, std::uint64_t offset, const std::string& message) {
    return IoError(path, path.string() + ": at byte " + std::to_string(offset) + ": " + message, 0);
}

IoError IoError::atLine(const std::filesystem::path& path, std::uint64_t line, const std::string& message) {
    return IoError(path, path.string() + ": line " + std::to_string(line) + ": " + message, 0);
}

} // namespace slabcast
