// SPDX-License-Identifier: BSD-3-Clause
// Placeholder: being written.
#include "io/volume_reader.h"
namespace slabcast {
Volume readLegacyVtk(const FileBuffer& file, const ReadOptions&) { throw IoError(file.path(), "reader not written yet"); }
}
