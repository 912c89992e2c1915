// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <filesystem>
#include <string_view>

namespace slabcast {

/// Writes `bytes` to `path` atomically: to a new, uniquely named temporary file in the same folder (created
/// with O_EXCL), flushed and fsync'ed, then renamed onto `path`. On any failure the temporary file is removed
/// and a previous file at `path` is left as it was. Throws IoError naming `path` and the reason (missing or
/// unwritable folder, disk full, ...).
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

} // namespace slabcast
