// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the progressive .slabh reader, fed in two pieces (the split taken from the first byte), as
// a network transfer would arrive.
#include "data/error.h"
#include "hierarchy/hierarchy_file.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto* bytes = reinterpret_cast<const std::byte*>(data);
    const std::size_t split = size == 0 ? 0 : std::size_t(data[0]) * size / 256;
    try {
        slabcast::HierarchyStreamReader reader("fuzz.slabh", size);
        reader.feed({bytes, split});
        reader.feed({bytes + split, size - split});
        (void)reader.finish();
        (void)reader.hierarchy();
    } catch (const slabcast::Error&) {
    }
    return 0;
}
