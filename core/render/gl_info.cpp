// SPDX-License-Identifier: BSD-3-Clause
#include "render/gl_info.h"

#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QSurfaceFormat>

namespace slabcast {

std::optional<GlInfo> probeGlContext() {
    QSurfaceFormat format;
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    QOpenGLContext context;
    context.setFormat(format);
    if (!context.create()) return std::nullopt;
    QOffscreenSurface surface;
    surface.setFormat(context.format());
    surface.create();
    if (!surface.isValid() || !context.makeCurrent(&surface)) return std::nullopt;
    QOpenGLFunctions* gl = context.functions();
    auto str = [&](GLenum name) {
        const auto* s = reinterpret_cast<const char*>(gl->glGetString(name));
        return std::string(s ? s : "");
    };
    GlInfo info{str(GL_VENDOR), str(GL_RENDERER), str(GL_VERSION), context.format().majorVersion(),
                context.format().minorVersion(), context.format().profile() == QSurfaceFormat::CoreProfile};
    context.doneCurrent();
    return info;
}

} // namespace slabcast
