// SPDX-License-Identifier: BSD-3-Clause
// The GL compositor for a benchmark, when a display is there (run under xvfb-run with QT_QPA_PLATFORM=xcb).
#pragma once

#include "render/gl_compositor.h"

#include <QGuiApplication>

#include <cstdlib>
#include <memory>
#include <string>

namespace slabcast::bench {

/// The application, an offscreen OpenGL 3.3 context current on this thread and a GlCompositor in it; `gl` is
/// null without a display or a context (`reason` says why). Members are destroyed compositor first, context
/// next, application last, as they must be.
struct BenchGl {
    std::unique_ptr<QGuiApplication> app;
    std::unique_ptr<OffscreenGl> context;
    std::unique_ptr<GlCompositor> gl;
    std::string reason = "no display (DISPLAY is not set)";

    BenchGl(int& argc, char** argv) {
        if (!std::getenv("DISPLAY")) return;
        app = std::make_unique<QGuiApplication>(argc, argv);
        context = std::make_unique<OffscreenGl>();
        if (!context->create()) {
            reason = context->reason();
            return;
        }
        gl = std::make_unique<GlCompositor>();
        gl->initialize();
    }
};

} // namespace slabcast::bench
