// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the session parser and the ParaView preset and camera importers on arbitrary text.
#include "data/error.h"
#include "model/preset_export.h"
#include "model/session.h"
#include "model/transfer_function_io.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        (void)slabcast::parseSession(text, "fuzz.slabcast");
    } catch (const slabcast::Error&) {
    }
    try {
        (void)slabcast::parseParaViewPreset(text, "fuzz.json");
    } catch (const slabcast::Error&) {
    }
    try {
        (void)slabcast::parseParaViewCamera(text, "fuzz.pvcc");
    } catch (const slabcast::Error&) {
    }
    return 0;
}
