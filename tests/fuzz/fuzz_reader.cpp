// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target for one reader, chosen at build time (SLABCAST_FUZZ_READER, e.g. readGmsh): every input
// must give a Volume or a slabcast::Error, never a crash, a hang, a leak or an allocation the bytes cannot
// back (the runner's allocation limit).
#include "data/error.h"
#include "io/file_buffer.h"
#include "io/volume_reader.h"

#include <cstddef>
#include <cstdint>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<std::byte> bytes(size);
    for (std::size_t i = 0; i < size; ++i)
        bytes[i] = std::byte{data[i]};
    const slabcast::FileBuffer file = slabcast::FileBuffer::fromBytes("fuzz.input", std::move(bytes));
    try {
        const slabcast::Volume v = slabcast::SLABCAST_FUZZ_READER(file, slabcast::ReadOptions{});
        (void)v.pointCount();
    } catch (const slabcast::Error&) {
        // Bad input must end here, with a message.
    }
    return 0;
}
