// SPDX-License-Identifier: BSD-3-Clause
#include "io/atomic_file.h"

#include "data/error.h"

#include <cerrno>
#include <cstdio>
#include <random>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace slabcast {

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
    const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    std::random_device device;
    std::mt19937 rng(device() ^ static_cast<unsigned>(::getpid()));
    std::filesystem::path temp;
    int fd = -1;
    for (int attempt = 0; attempt < 16 && fd < 0; ++attempt) {
        char suffix[24];
        std::snprintf(suffix, sizeof suffix, ".tmp-%08x", static_cast<unsigned>(rng()));
        temp = folder / ("." + path.filename().string() + suffix);
        fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST)
            throw IoError(path, "cannot create a temporary file in " + folder.string() + ": " +
                                    std::generic_category().message(errno));
    }
    if (fd < 0) throw IoError(path, "cannot find a free temporary file name in " + folder.string());
    std::size_t written = 0;
    int error = 0;
    while (written < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
        if (n < 0) {
            if (errno == EINTR) continue;
            error = errno;
            break;
        }
        written += std::size_t(n);
    }
    if (!error && ::fsync(fd) != 0) error = errno;
    if (::close(fd) != 0 && !error) error = errno;
    if (error) {
        std::remove(temp.c_str());
        throw IoError(path, "cannot write it (" + std::generic_category().message(error) + "); nothing was changed");
    }
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec) {
        std::remove(temp.c_str());
        throw IoError(path, "cannot replace it: " + ec.message() + "; nothing was changed");
    }
}

} // namespace slabcast
