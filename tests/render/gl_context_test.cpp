// SPDX-License-Identifier: BSD-3-Clause
// The compositor needs an OpenGL 3.3 core context with float render targets; this checks that one can be
// made where the GL tests run, and skips (exit 77) where there is no display or no GL.
#include "render/gl_info.h"

#include <QGuiApplication>

#include <cstdio>
#include <cstdlib>
#include <cstring>

int main(int argc, char** argv) {
    const char* platform = std::getenv("QT_QPA_PLATFORM");
    if ((!platform || std::strcmp(platform, "xcb") == 0) && !std::getenv("DISPLAY")) {
        std::puts("SKIP: no X display (run under xvfb-run -a with QT_QPA_PLATFORM=xcb)");
        return 77;
    }
    QGuiApplication app(argc, argv);
    const auto info = slabcast::probeGlContext();
    if (!info) {
        std::puts("SKIP: no OpenGL 3.3 core context could be made");
        return 77;
    }
    std::printf("GL %d.%d %s: %s (%s)\n", info->major, info->minor, info->coreProfile ? "core" : "compat",
                info->renderer.c_str(), info->vendor.c_str());
    if (info->major * 10 + info->minor < 33 || !info->coreProfile) {
        std::puts("FAIL: expected a 3.3 core profile context");
        return 1;
    }
    return 0;
}
