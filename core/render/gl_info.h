// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>

namespace slabcast {

struct GlInfo {
    std::string vendor, renderer, version;
    int major = 0, minor = 0;
    bool coreProfile = false;
};

/// Creates an offscreen OpenGL 3.3 core context (needs a QGuiApplication) and reports what it got;
/// nullopt when no context can be made (no display, no GL).
std::optional<GlInfo> probeGlContext();

} // namespace slabcast
