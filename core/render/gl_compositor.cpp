// SPDX-License-Identifier: BSD-3-Clause
#include "render/gl_compositor.h"

#include "data/error.h"

#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions_3_3_Core>
#include <QOpenGLShaderProgram>
#include <QOpenGLVersionFunctionsFactory>
#include <QSurfaceFormat>

#include <glm/gtc/type_ptr.hpp>

#include <array>
#include <cmath>
#include <vector>

namespace slabcast {

struct GlCompositor::Gl {
    QOpenGLFunctions_3_3_Core* f = nullptr;
    QOpenGLShaderProgram slab;
    QOpenGLShaderProgram lines;
    GLuint fbo = 0, depth = 0;
    int width = 0, height = 0;       ///< the depth buffer's (and the frame being drawn's) size
    std::array<GLuint, 2> colour{0, 0};
    std::array<int, 2> colourWidth{0, 0}, colourHeight{0, 0};
    int back = 0;                    ///< index of the colour texture frames draw into
    bool hasFront = false;           ///< colour[1 - back] holds a complete frame
    GLuint vao = 0, vbo = 0, ibo = 0;
    GLuint lineVao = 0, lineVbo = 0;
    GLuint tableBuffer = 0, tableTexture = 0;
    int tableSize = 0;
    std::vector<float> vertices; ///< upload scratch: x, y, w * value, w per vertex
    glm::mat4 projection{1.0f};
};

namespace {

void buildProgram(QOpenGLShaderProgram& program, const char* vertex, const char* fragment) {
    if (!program.addShaderFromSourceFile(QOpenGLShader::Vertex, vertex) ||
        !program.addShaderFromSourceFile(QOpenGLShader::Fragment, fragment) || !program.link())
        throw Error("cannot build the OpenGL shaders " + std::string(vertex) + " and " + fragment + ": " +
                    program.log().toStdString());
}

} // namespace

GlCompositor::GlCompositor() : m_gl(std::make_unique<Gl>()) {}

GlCompositor::~GlCompositor() {
    Gl& g = *m_gl;
    if (!g.f || !QOpenGLContext::currentContext()) return; // the context went first: GL freed its objects
    g.f->glDeleteFramebuffers(1, &g.fbo);
    g.f->glDeleteTextures(2, g.colour.data());
    g.f->glDeleteRenderbuffers(1, &g.depth);
    g.f->glDeleteVertexArrays(1, &g.vao);
    g.f->glDeleteBuffers(1, &g.vbo);
    g.f->glDeleteBuffers(1, &g.ibo);
    g.f->glDeleteVertexArrays(1, &g.lineVao);
    g.f->glDeleteBuffers(1, &g.lineVbo);
    g.f->glDeleteBuffers(1, &g.tableBuffer);
    g.f->glDeleteTextures(1, &g.tableTexture);
}

void GlCompositor::initialize() {
    QOpenGLContext* context = QOpenGLContext::currentContext();
    if (!context) throw Error("GlCompositor::initialize: no current OpenGL context");
    Gl& g = *m_gl;
    g.f = QOpenGLVersionFunctionsFactory::get<QOpenGLFunctions_3_3_Core>(context);
    if (!g.f || !g.f->initializeOpenGLFunctions())
        throw Error("the OpenGL context (" + std::to_string(context->format().majorVersion()) + "." +
                    std::to_string(context->format().minorVersion()) + ") is not a 3.3 core context");
    buildProgram(g.slab, ":/shaders/slab.vert", ":/shaders/slab.frag");
    buildProgram(g.lines, ":/shaders/lines.vert", ":/shaders/lines.frag");

    QOpenGLFunctions_3_3_Core& f = *g.f;
    f.glGenVertexArrays(1, &g.vao);
    f.glGenBuffers(1, &g.vbo);
    f.glGenBuffers(1, &g.ibo);
    f.glBindVertexArray(g.vao);
    f.glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    f.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    f.glEnableVertexAttribArray(0);
    f.glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    f.glEnableVertexAttribArray(1);
    f.glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                            reinterpret_cast<const void*>(2 * sizeof(float)));
    f.glBindVertexArray(0);

    f.glGenVertexArrays(1, &g.lineVao);
    f.glGenBuffers(1, &g.lineVbo);
    f.glBindVertexArray(g.lineVao);
    f.glBindBuffer(GL_ARRAY_BUFFER, g.lineVbo);
    f.glEnableVertexAttribArray(0);
    f.glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    f.glBindVertexArray(0);

    f.glGenBuffers(1, &g.tableBuffer);
    f.glGenTextures(1, &g.tableTexture);
}

int GlCompositor::maxFramebufferSize() const {
    if (!m_gl->f) return 0;
    GLint texture = 0, renderbuffer = 0, viewport[2] = {0, 0};
    m_gl->f->glGetIntegerv(GL_MAX_TEXTURE_SIZE, &texture);
    m_gl->f->glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &renderbuffer);
    m_gl->f->glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
    return std::min({texture, renderbuffer, viewport[0], viewport[1]});
}

std::string GlCompositor::renderer() const {
    if (!m_gl->f) return {};
    const auto* s = reinterpret_cast<const char*>(m_gl->f->glGetString(GL_RENDERER));
    return s ? s : "";
}

void GlCompositor::setSettings(const CompositorSettings& settings) {
    settings.validate();
    if (m_gl->f) {
        const int limit = maxFramebufferSize();
        if (settings.width > limit || settings.height > limit)
            throw RangeError("frame " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                             " outside the OpenGL framebuffer limit [1, " + std::to_string(limit) +
                             "] per side; render it in tiles");
    }
    m_settings = settings;
}

void GlCompositor::setTransferTable(std::shared_ptr<const TransferTable> table) {
    m_table = std::move(table);
    m_tableDirty = true;
}

void GlCompositor::setWireframes(bool boundingBox, bool clipBox) {
    m_showBounds = boundingBox;
    m_showClip = clipBox;
}

unsigned int GlCompositor::texture() const {
    return m_gl->hasFront ? m_gl->colour[std::size_t(1 - m_gl->back)] : 0u;
}

void GlCompositor::beginFrame(const FrameInfo& frame) {
    Gl& g = *m_gl;
    if (!g.f) throw Error("GlCompositor: initialize() was not called");
    if (!m_table) throw Error("GlCompositor: no transfer table is set");
    QOpenGLFunctions_3_3_Core& f = *g.f;
    m_frame = frame;
    m_trianglesDrawn = 0;

    if (g.fbo == 0) {
        f.glGenFramebuffers(1, &g.fbo);
        f.glGenTextures(2, g.colour.data());
        f.glGenRenderbuffers(1, &g.depth);
    }
    const std::size_t back = std::size_t(g.back);
    const bool colourResized = g.colourWidth[back] != m_settings.width || g.colourHeight[back] != m_settings.height;
    const bool depthResized = g.width != m_settings.width || g.height != m_settings.height;
    if (colourResized) {
        f.glBindTexture(GL_TEXTURE_2D, g.colour[back]);
        f.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, m_settings.width, m_settings.height, 0, GL_RGBA, GL_FLOAT,
                       nullptr);
        f.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        f.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        g.colourWidth[back] = m_settings.width;
        g.colourHeight[back] = m_settings.height;
    }
    if (depthResized) {
        f.glBindRenderbuffer(GL_RENDERBUFFER, g.depth);
        f.glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, m_settings.width, m_settings.height);
        g.width = m_settings.width;
        g.height = m_settings.height;
    }
    f.glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    f.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, g.colour[back], 0);
    f.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g.depth);
    if ((colourResized || depthResized) && f.glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error("cannot make a " + std::to_string(m_settings.width) + "x" + std::to_string(m_settings.height) +
                    " RGBA32F framebuffer");
    if (m_tableDirty) {
        const std::vector<glm::vec4>& samples = m_table->samples();
        f.glBindBuffer(GL_TEXTURE_BUFFER, g.tableBuffer);
        f.glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(samples.size() * sizeof(glm::vec4)), samples.data(),
                       GL_STATIC_DRAW);
        f.glBindTexture(GL_TEXTURE_BUFFER, g.tableTexture);
        f.glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, g.tableBuffer);
        g.tableSize = int(samples.size());
        m_tableDirty = false;
    }

    f.glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    f.glViewport(0, 0, g.width, g.height);
    f.glDisable(GL_CULL_FACE);
    f.glDisable(GL_SCISSOR_TEST);
    f.glClearColor(0, 0, 0, 0);
    f.glClearDepth(1.0);
    f.glDepthMask(GL_TRUE);
    f.glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    const double aspect = double(m_settings.fullWidth()) / double(m_settings.fullHeight());
    const NearFar depth = frame.camera.nearFar(frame.bounds);
    g.projection = glm::mat4(m_settings.regionMatrix() *
                             frame.camera.projectionMatrix(aspect, depth.nearDistance, depth.farDistance));

    const bool lines = m_showBounds || (m_showClip && frame.clipBox);
    if (lines) drawWireframes();

    m_frameTable = m_table;
    m_frameLines = lines;
    m_frameOpen = true;
    bindSlabState();
}

void GlCompositor::bindSlabState() {
    Gl& g = *m_gl;
    QOpenGLFunctions_3_3_Core& f = *g.f;
    const FrameInfo& frame = m_frame;
    const TransferTable& table = *m_frameTable;
    // Slabs: over blending, tested against the wireframes' depth but not writing any.
    if (m_frameLines) {
        f.glEnable(GL_DEPTH_TEST);
        f.glDepthFunc(GL_LESS);
    } else {
        f.glDisable(GL_DEPTH_TEST);
    }
    f.glDepthMask(GL_FALSE);
    f.glEnable(GL_BLEND);
    f.glBlendEquation(GL_FUNC_ADD);
    f.glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

    g.slab.bind();
    g.slab.setUniformValue("uProjection", QMatrix4x4(glm::value_ptr(glm::transpose(g.projection))));
    g.slab.setUniformValue("uOrigin", float(frame.origin.x), float(frame.origin.y), float(frame.origin.z));
    g.slab.setUniformValue("uPerVertex", m_settings.classification == Classification::PerVertex);
    g.slab.setUniformValue("uTableMap", float(table.coordinateOffset()), float(table.coordinateFactor()),
                           table.logScale() ? 1.0f : 0.0f);
    g.slab.setUniformValue("uTableSize", g.tableSize);
    g.slab.setUniformValue("uSigmaScale", float(1.0 / table.unitDistance()));
    g.slab.setUniformValue("uPerspective", frame.camera.projection == Projection::Perspective);
    g.slab.setUniformValue("uTable", 0);
    f.glActiveTexture(GL_TEXTURE0);
    f.glBindTexture(GL_TEXTURE_BUFFER, g.tableTexture);
    f.glBindVertexArray(g.vao);
}

void GlCompositor::resumeFrame() {
    Gl& g = *m_gl;
    if (!g.f || !m_frameOpen) throw Error("GlCompositor::resumeFrame: no frame is open (beginFrame first)");
    QOpenGLFunctions_3_3_Core& f = *g.f;
    f.glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    f.glViewport(0, 0, g.width, g.height);
    f.glDisable(GL_CULL_FACE);
    f.glDisable(GL_SCISSOR_TEST);
    f.glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    bindSlabState();
}

void GlCompositor::drawWireframes() {
    Gl& g = *m_gl;
    QOpenGLFunctions_3_3_Core& f = *g.f;
    std::vector<float> vertices;
    const auto addBox = [&](const Bounds& box) {
        if (box.isEmpty()) return;
        std::array<glm::dvec3, 8> c;
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 p((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                               (i & 4) ? box.max.z : box.min.z);
            c[std::size_t(i)] = glm::dvec3(m_frame.view * glm::dvec4(p, 1.0));
        }
        // The 12 edges: corners differing in one bit.
        for (int i = 0; i < 8; ++i)
            for (int bit = 1; bit < 8; bit <<= 1)
                if (!(i & bit))
                    for (const glm::dvec3& p : {c[std::size_t(i)], c[std::size_t(i | bit)]}) {
                        vertices.push_back(float(p.x));
                        vertices.push_back(float(p.y));
                        vertices.push_back(float(p.z));
                    }
    };
    if (m_showBounds) addBox(m_frame.bounds);
    const std::size_t boundsVertices = vertices.size() / 3;
    if (m_showClip && m_frame.clipBox) addBox(*m_frame.clipBox);
    if (vertices.empty()) return;

    f.glEnable(GL_DEPTH_TEST);
    f.glDepthFunc(GL_LESS);
    f.glDepthMask(GL_TRUE);
    f.glDisable(GL_BLEND);
    g.lines.bind();
    g.lines.setUniformValue("uProjection", QMatrix4x4(glm::value_ptr(glm::transpose(g.projection))));
    f.glBindVertexArray(g.lineVao);
    f.glBindBuffer(GL_ARRAY_BUFFER, g.lineVbo);
    f.glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(), GL_STREAM_DRAW);
    g.lines.setUniformValue("uColor", 0.75f, 0.75f, 0.75f, 1.0f);
    f.glDrawArrays(GL_LINES, 0, GLsizei(boundsVertices));
    g.lines.setUniformValue("uColor", 1.0f, 0.8f, 0.2f, 1.0f);
    f.glDrawArrays(GL_LINES, GLint(boundsVertices), GLsizei(vertices.size() / 3 - boundsVertices));
    f.glBindVertexArray(0);
}

void GlCompositor::consumeSlab(const MeshedSlab& slab) {
    Gl& g = *m_gl;
    QOpenGLFunctions_3_3_Core& f = *g.f;
    const std::size_t n = slab.positions.size();
    g.vertices.resize(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
        const float v = slab.values[i];
        const bool finite = std::isfinite(v);
        float* out = &g.vertices[4 * i];
        out[0] = slab.positions[i].x;
        out[1] = slab.positions[i].y;
        out[2] = finite ? v : 0.0f;
        out[3] = finite ? 1.0f : 0.0f;
    }
    // Orphan and refill: the driver need not wait for the previous slab's draw. (The array buffer binding
    // is not part of the vertex array's state; the element buffer binding is.)
    f.glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    f.glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(g.vertices.size() * sizeof(float)), nullptr, GL_STREAM_DRAW);
    f.glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(g.vertices.size() * sizeof(float)), g.vertices.data());
    f.glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(slab.triangles.size() * sizeof(std::uint32_t)), nullptr,
                   GL_STREAM_DRAW);
    f.glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, GLsizeiptr(slab.triangles.size() * sizeof(std::uint32_t)),
                      slab.triangles.data());
    g.slab.setUniformValue("uPlaneZ", float(slab.planeZ));
    g.slab.setUniformValue("uThickness", float(slab.thickness));
    f.glDrawElements(GL_TRIANGLES, GLsizei(slab.triangles.size()), GL_UNSIGNED_INT, nullptr);
    m_trianglesDrawn += slab.triangles.size() / 3;
}

void GlCompositor::endFrame(bool) {
    Gl& g = *m_gl;
    QOpenGLFunctions_3_3_Core& f = *g.f;
    f.glBindVertexArray(0);
    g.slab.release();
    f.glDisable(GL_BLEND);
    f.glDepthMask(GL_TRUE);
    f.glFlush();
    if (m_frameOpen) { // the frame just drawn becomes the front (texture(), image()); the next draws into the other
        g.back = 1 - g.back;
        g.hasFront = true;
    }
    m_frameOpen = false;
}

ImageRgba GlCompositor::image() const {
    const Gl& g = *m_gl;
    if (!g.f || g.fbo == 0 || !g.hasFront) return {};
    QOpenGLFunctions_3_3_Core& f = *g.f;
    const std::size_t front = std::size_t(1 - g.back);
    const int width = g.colourWidth[front], height = g.colourHeight[front];
    ImageRgba out(width, height);
    std::vector<glm::vec4> rows(std::size_t(width) * std::size_t(height));
    // The texture itself, not the framebuffer (which has the back texture attached).
    f.glBindTexture(GL_TEXTURE_2D, g.colour[front]);
    f.glPixelStorei(GL_PACK_ALIGNMENT, 4);
    f.glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_FLOAT, rows.data());
    f.glBindTexture(GL_TEXTURE_2D, 0);
    // GL's row 0 is the bottom one.
    for (int r = 0; r < height; ++r)
        std::copy_n(rows.begin() + std::ptrdiff_t(r) * width, width, &out.at(0, height - 1 - r));
    return out;
}

struct OffscreenGl::Impl {
    QOpenGLContext context;
    QOffscreenSurface surface;
};

OffscreenGl::OffscreenGl() : m_impl(std::make_unique<Impl>()) {}

OffscreenGl::~OffscreenGl() {
    if (m_impl->context.isValid()) m_impl->context.doneCurrent();
}

bool OffscreenGl::create() {
    QSurfaceFormat format;
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    m_impl->context.setFormat(format);
    if (!m_impl->context.create()) {
        m_reason = "no OpenGL 3.3 context can be created (no display or no GL driver)";
        return false;
    }
    m_impl->surface.setFormat(m_impl->context.format());
    m_impl->surface.create();
    if (!m_impl->surface.isValid() || !m_impl->context.makeCurrent(&m_impl->surface)) {
        m_reason = "the OpenGL context cannot be made current on an offscreen surface";
        return false;
    }
    const QSurfaceFormat got = m_impl->context.format();
    if (got.majorVersion() * 10 + got.minorVersion() < 33) {
        m_reason = "the OpenGL context is version " + std::to_string(got.majorVersion()) + "." +
                   std::to_string(got.minorVersion()) + "; 3.3 core is needed";
        return false;
    }
    return true;
}

void OffscreenGl::makeCurrent() {
    m_impl->context.makeCurrent(&m_impl->surface);
}

} // namespace slabcast
