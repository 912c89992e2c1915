// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace slabcast {

/// Base of every exception the core throws.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A parameter given through the API is outside its documented range.
class RangeError : public Error {
public:
    using Error::Error;
};

/// A file cannot be read: unreadable, unsupported, truncated or corrupt. The message names the path, the
/// byte offset or line where it went wrong, and what was expected there.
class IoError : public Error {
public:
    /// "PATH: MESSAGE"
    IoError(const std::filesystem::path& path, const std::string& message);

    /// "PATH: at byte OFFSET: MESSAGE"
    static IoError atByte(const std::filesystem::path& path, std::uint64_t offset, const std::string& message);
    /// "PATH: line LINE: MESSAGE"
    static IoError atLine(const std::filesystem::path& path, std::uint64_t line, const std::string& message);

    const std::filesystem::path& path() const { return m_path; }

private:
    IoError(const std::filesystem::path& path, std::string fullMessage, int);
    std::filesystem::path m_path;
};

} // namespace slabcast
