// SPDX-License-Identifier: BSD-3-Clause
#include "render/gl_compositor.h"

#include "data/boundary_surface.h"
#include "data/error.h"
#include "pipeline/worker_pool.h"
#include "render/boundary_crossings.h"

#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions_3_3_Core>
#include <QOpenGLShaderProgram>
#include <QOpenGLVersionFunctionsFactory>
#include <QSurfaceFormat>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <thread>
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

    // Occupancy: the boundary surface and its depth-peeling targets.
    QOpenGLShaderProgram boundary;
    GLuint surfaceVao = 0, surfaceVbo = 0, surfaceIbo = 0;
    GLsizei surfaceIndices = 0;
    GLuint peelFbo = 0, peelDepth = 0, layers = 0, query = 0;
    std::array<GLuint, 2> keys{0, 0};
    int peelWidth = 0, peelHeight = 0;
    int layerCapacity = 0; ///< layers the array holds: four per array layer (its RGBA channels)
    OccupancyStats occupancy; ///< the open or last frame's
    bool convexPass = false;  ///< the layers hold the nearest and the farthest crossing (peelBoundary)
    bool software = false;    ///< the renderer is a software rasterizer (initialize)
    // OccupancySource::Cpu: the crossings, rasterized on `pool`, and their upload in the layers' layout.
    std::unique_ptr<WorkerPool> pool;
    BoundaryCrossings crossings;
    std::vector<float> layerUpload;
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
    g.f->glDeleteVertexArrays(1, &g.surfaceVao);
    g.f->glDeleteBuffers(1, &g.surfaceVbo);
    g.f->glDeleteBuffers(1, &g.surfaceIbo);
    g.f->glDeleteFramebuffers(1, &g.peelFbo);
    g.f->glDeleteRenderbuffers(1, &g.peelDepth);
    g.f->glDeleteTextures(1, &g.layers);
    g.f->glDeleteTextures(2, g.keys.data());
    g.f->glDeleteQueries(1, &g.query);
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
    buildProgram(g.boundary, ":/shaders/boundary.vert", ":/shaders/boundary.frag");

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

    f.glGenVertexArrays(1, &g.surfaceVao);
    f.glGenBuffers(1, &g.surfaceVbo);
    f.glGenBuffers(1, &g.surfaceIbo);
    f.glBindVertexArray(g.surfaceVao);
    f.glBindBuffer(GL_ARRAY_BUFFER, g.surfaceVbo);
    f.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.surfaceIbo);
    f.glEnableVertexAttribArray(0);
    f.glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    f.glBindVertexArray(0);
    f.glGenQueries(1, &g.query);

    std::string r = renderer();
    std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    g.software = r.find("llvmpipe") != std::string::npos || r.find("softpipe") != std::string::npos ||
                 r.find("swiftshader") != std::string::npos || r.find("software") != std::string::npos;
}

bool GlCompositor::softwareRenderer() const { return m_gl->software; }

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

void GlCompositor::setBoundary(std::shared_ptr<const BoundarySurface> surface) {
    m_boundary = surface && surface->usable() ? std::move(surface) : nullptr;
    m_boundaryDirty = true;
}

void GlCompositor::setMaxBoundaryLayers(int layers) {
    if (layers < 2 || layers > kMaxBoundaryLayers)
        throw RangeError("boundary layers " + std::to_string(layers) + " outside [2, " +
                         std::to_string(kMaxBoundaryLayers) + "]");
    m_maxLayers = layers;
}

OccupancyStats GlCompositor::occupancyStats() const { return m_gl->occupancy; }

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

    const double aspect = double(m_settings.fullWidth()) / double(m_settings.fullHeight());
    const NearFar depth = frame.camera.nearFar(frame.bounds);
    g.projection = glm::mat4(m_settings.regionMatrix() *
                             frame.camera.projectionMatrix(aspect, depth.nearDistance, depth.farDistance));
    peelBoundary();

    f.glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    f.glViewport(0, 0, g.width, g.height);
    f.glDisable(GL_CULL_FACE);
    f.glDisable(GL_SCISSOR_TEST);
    f.glClearColor(0, 0, 0, 0);
    f.glClearDepth(1.0);
    f.glDepthMask(GL_TRUE);
    f.glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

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

    const OccupancyStats& o = g.occupancy;
    g.slab.setUniformValue("uOccupancy", o.on);
    g.slab.setUniformValue("uLayers", 1);
    g.slab.setUniformValue("uLayerCount", o.layers);
    g.slab.setUniformValue("uLayerOverflow", o.overflowPixels > 0);
    g.slab.setUniformValue("uConvexLayers", o.on && g.convexPass);
    const bool clipped = o.on && frame.clipBox.has_value();
    g.slab.setUniformValue("uClipped", clipped);
    if (clipped) {
        // View space -> the clip box's unit cube (a flat box keeps a tiny extent, so the map stays finite).
        const Bounds& box = *frame.clipBox;
        const glm::dvec3 size = glm::max(box.max - box.min, glm::dvec3(1e-30));
        const glm::dmat4 toBox = glm::scale(glm::dmat4(1.0), 1.0 / size) *
                                 glm::translate(glm::dmat4(1.0), -box.min) * glm::inverse(frame.view);
        g.slab.setUniformValue("uViewToBox", QMatrix4x4(glm::value_ptr(glm::transpose(glm::mat4(toBox)))));
    }
    f.glActiveTexture(GL_TEXTURE1);
    f.glBindTexture(GL_TEXTURE_2D_ARRAY, o.on ? g.layers : 0);
    f.glActiveTexture(GL_TEXTURE0);
    f.glBindVertexArray(g.vao);
}

void GlCompositor::peelBoundary() {
    Gl& g = *m_gl;
    QOpenGLFunctions_3_3_Core& f = *g.f;
    OccupancyStats& o = g.occupancy;
    o = {};
    if (!m_boundary) return;
    const auto t0 = std::chrono::steady_clock::now();
    const BoundarySurface& surface = *m_boundary;
    if (m_boundaryDirty) {
        f.glBindVertexArray(g.surfaceVao);
        f.glBindBuffer(GL_ARRAY_BUFFER, g.surfaceVbo);
        f.glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(surface.positions.size() * sizeof(glm::vec3)),
                       surface.positions.data(), GL_STATIC_DRAW);
        f.glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(surface.triangles.size() * sizeof(std::uint32_t)),
                       surface.triangles.data(), GL_STATIC_DRAW);
        f.glBindVertexArray(0);
        g.surfaceIndices = GLsizei(surface.triangles.size());
        m_boundaryDirty = false;
    }
    if (g.peelFbo == 0) {
        f.glGenFramebuffers(1, &g.peelFbo);
        f.glGenRenderbuffers(1, &g.peelDepth);
        f.glGenTextures(1, &g.layers);
        f.glGenTextures(2, g.keys.data());
    }
    // A convex surface (a point cloud's hull) seen from outside its bounds has at most two crossings per ray, the
    // nearest and the farthest: one pass with MAX blending finds both (no depth test, no query), which is what
    // navigation frames of point clouds need. From inside (an eye in the bounds) its near plane may cut the
    // surface: then the general peeling, which counts the crossings, or the CPU's crossings.
    const Bounds& box = m_frame.bounds;
    const glm::dvec3 eye = m_frame.camera.eye;
    const bool eyeInBounds = eye.x >= box.min.x && eye.x <= box.max.x && eye.y >= box.min.y &&
                             eye.y <= box.max.y && eye.z >= box.min.z && eye.z <= box.max.z;
    const bool convex = surface.source == BoundarySurface::Source::ConvexHull &&
                        (m_frame.camera.projection == Projection::Orthographic || !eyeInBounds);
    if (m_occupancySource == OccupancySource::Cpu ||
        (m_occupancySource == OccupancySource::Auto && g.software && !convex)) {
        uploadCpuCrossings();
        o.on = true;
        o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return;
    }
    const int width = m_settings.width, height = m_settings.height;
    // Four layers per texel (RGBA), so that a slab fragment reads a pixel's first four in one fetch.
    const auto allocateLayers = [&](int capacity) {
        capacity = (capacity + 3) / 4 * 4;
        f.glBindTexture(GL_TEXTURE_2D_ARRAY, g.layers);
        f.glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGBA32F, width, height, capacity / 4, 0, GL_RGBA, GL_FLOAT, nullptr);
        f.glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        f.glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        f.glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
        g.layerCapacity = capacity;
    };
    if (g.peelWidth != width || g.peelHeight != height) {
        for (GLuint key : g.keys) {
            f.glBindTexture(GL_TEXTURE_2D, key);
            f.glTexImage2D(GL_TEXTURE_2D, 0, GL_RG32UI, width, height, 0, GL_RG_INTEGER, GL_UNSIGNED_INT, nullptr);
            f.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            f.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        }
        f.glBindTexture(GL_TEXTURE_2D, 0);
        f.glBindRenderbuffer(GL_RENDERBUFFER, g.peelDepth);
        f.glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
        allocateLayers(std::min(4, m_maxLayers + 1));
        g.peelWidth = width;
        g.peelHeight = height;
    }

    // Surface coordinates -> view space relative to the frame's origin, composed in double.
    const glm::dmat4 toView = glm::translate(glm::dmat4(1.0), -m_frame.origin) * m_frame.view *
                              glm::translate(glm::dmat4(1.0), surface.origin);
    f.glBindFramebuffer(GL_FRAMEBUFFER, g.peelFbo);
    f.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g.peelDepth);
    const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    f.glDrawBuffers(2, buffers);
    f.glViewport(0, 0, width, height);
    f.glDisable(GL_BLEND);
    f.glDisable(GL_CULL_FACE);
    f.glDisable(GL_SCISSOR_TEST);
    f.glEnable(GL_DEPTH_TEST);
    f.glDepthFunc(GL_LESS);
    f.glDepthMask(GL_TRUE);
    f.glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    g.boundary.bind();
    g.boundary.setUniformValue("uProjection", QMatrix4x4(glm::value_ptr(glm::transpose(g.projection))));
    g.boundary.setUniformValue("uToView", QMatrix4x4(glm::value_ptr(glm::transpose(glm::mat4(toView)))));
    g.boundary.setUniformValue("uOrigin", float(m_frame.origin.x), float(m_frame.origin.y), float(m_frame.origin.z));
    g.boundary.setUniformValue("uPrevious", 1);
    f.glBindVertexArray(g.surfaceVao);

    g.convexPass = convex;
    g.boundary.setUniformValue("uConvex", g.convexPass);
    if (g.convexPass) {
        f.glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, g.layers, 0, 0);
        f.glDrawBuffers(1, buffers);
        f.glDisable(GL_DEPTH_TEST);
        f.glEnable(GL_BLEND);
        f.glBlendEquation(GL_MAX);
        const GLfloat none[4] = {-1e30f, -1e30f, -1e30f, -1e30f};
        f.glClearBufferfv(GL_COLOR, 0, none);
        f.glDrawElements(GL_TRIANGLES, g.surfaceIndices, GL_UNSIGNED_INT, nullptr);
        f.glBlendEquation(GL_FUNC_ADD);
        f.glDisable(GL_BLEND);
        o.layers = 2;
    }

    // Pass k peels layer k; a pass that draws nothing ends it. Pass m_maxLayers only finds the pixels with more
    // layers than the cap (they keep the whole slab). The layers grow on demand, peeling again from the start.
    for (int k = 0; !g.convexPass; ++k) {
        if (k >= g.layerCapacity) {
            allocateLayers(std::min(2 * g.layerCapacity, m_maxLayers + 1));
            k = 0;
        }
        const GLuint key = g.keys[std::size_t(k % 2)], previous = g.keys[std::size_t(1 - k % 2)];
        // Layer k is channel k % 4 of array layer k / 4: the clear and the draw write that channel alone.
        f.glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, g.layers, 0, k / 4);
        f.glColorMaski(0, k % 4 == 0, k % 4 == 1, k % 4 == 2, k % 4 == 3);
        f.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, key, 0);
        if (k == 0 && f.glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw Error("cannot make the " + std::to_string(width) + "x" + std::to_string(height) +
                        " depth-peeling framebuffer of the occupancy");
        const GLfloat noLayer[4] = {1e30f, 1e30f, 1e30f, 1e30f}, farthest = 1.0f;
        const GLuint noKey[4] = {0xffffffffu, 0xffffffffu, 0u, 0u};
        f.glClearBufferfv(GL_COLOR, 0, noLayer);
        f.glClearBufferuiv(GL_COLOR, 1, noKey);
        f.glClearBufferfv(GL_DEPTH, 0, &farthest);
        f.glActiveTexture(GL_TEXTURE1);
        f.glBindTexture(GL_TEXTURE_2D, previous);
        g.boundary.setUniformValue("uFirst", k == 0);
        f.glBeginQuery(GL_ANY_SAMPLES_PASSED, g.query);
        f.glDrawElements(GL_TRIANGLES, g.surfaceIndices, GL_UNSIGNED_INT, nullptr);
        f.glEndQuery(GL_ANY_SAMPLES_PASSED);
        GLuint any = 0;
        f.glGetQueryObjectuiv(g.query, GL_QUERY_RESULT, &any);
        if (!any) {
            o.layers = k;
            break;
        }
        if (k == m_maxLayers) {
            o.layers = k;
            // The pixels this pass drew to have more layers than the cap.
            std::vector<GLuint> keys(std::size_t(width) * std::size_t(height) * 2);
            f.glReadBuffer(GL_COLOR_ATTACHMENT1);
            f.glPixelStorei(GL_PACK_ALIGNMENT, 4);
            f.glReadPixels(0, 0, width, height, GL_RG_INTEGER, GL_UNSIGNED_INT, keys.data());
            for (std::size_t i = 0; i < keys.size(); i += 2)
                o.overflowPixels += keys[i] != 0xffffffffu;
            break;
        }
    }
    f.glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    f.glBindTexture(GL_TEXTURE_2D, 0);
    f.glActiveTexture(GL_TEXTURE0);
    f.glBindVertexArray(0);
    g.boundary.release();
    f.glDrawBuffers(1, buffers);
    f.glDisable(GL_DEPTH_TEST);
    o.on = true;
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void GlCompositor::uploadCpuCrossings() {
    Gl& g = *m_gl;
    QOpenGLFunctions_3_3_Core& f = *g.f;
    OccupancyStats& o = g.occupancy;
    const int width = m_settings.width, height = m_settings.height;
    if (!g.pool && std::thread::hardware_concurrency() > 1) g.pool = std::make_unique<WorkerPool>(0);
    // The frame's projection and near plane exactly as CpuCompositor::beginFrame takes them.
    NearFar depth = m_frame.depth;
    const bool perspective = m_frame.camera.projection == Projection::Perspective;
    if (!(depth.nearDistance < depth.farDistance) || !std::isfinite(depth.nearDistance) ||
        !std::isfinite(depth.farDistance) || (perspective && !(depth.nearDistance > 0.0)))
        depth = {1.0, 2.0};
    const double aspect = double(m_settings.fullWidth()) / double(m_settings.fullHeight());
    const glm::dmat4 projection = m_settings.regionMatrix() *
                                  m_frame.camera.projectionMatrix(aspect, depth.nearDistance, depth.farDistance);
    BoundaryCrossings& x = g.crossings;
    computeBoundaryCrossings(*m_boundary, m_frame.view, projection, perspective, depth.nearDistance, width, height,
                             g.pool.get(), x);

    // Layer k of a pixel is channel k % 4 of array layer k / 4, GL's row 0 at the bottom; the layer after a pixel's
    // last holds kNoLayer. A pixel beyond the cap gets cap + 1 layers, which the slab shader reads as overflow.
    constexpr float kNoLayer = 1e30f;
    const int stored = int(std::min<std::uint32_t>(x.maxCount, std::uint32_t(m_maxLayers + 1)));
    const int capacity = std::max(4, (stored + 3) / 4 * 4);
    const std::size_t plane = std::size_t(width) * std::size_t(height) * 4;
    g.layerUpload.assign(plane * std::size_t(capacity / 4), kNoLayer);
    std::vector<std::size_t> overflow(std::size_t(height), 0);
    const auto packRow = [&](std::size_t row) {
        float* out = g.layerUpload.data() + (std::size_t(height) - 1 - row) * std::size_t(width) * 4;
        for (int col = x.rowFirst[row]; col <= x.rowLast[row]; ++col) {
            const std::size_t p = row * std::size_t(width) + std::size_t(col);
            const std::uint32_t begin = x.start[p], n = x.start[p + 1] - begin;
            overflow[row] += n > std::uint32_t(m_maxLayers);
            const std::uint32_t m = std::min(n, std::uint32_t(m_maxLayers + 1));
            for (std::uint32_t k = 0; k < m; ++k)
                out[std::size_t(k / 4) * plane + std::size_t(col) * 4 + k % 4] = x.depths[begin + k];
        }
    };
    if (g.pool) g.pool->parallelFor(std::size_t(height), packRow);
    else
        for (std::size_t row = 0; row < std::size_t(height); ++row) packRow(row);

    f.glBindTexture(GL_TEXTURE_2D_ARRAY, g.layers);
    f.glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    f.glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    if (g.layerCapacity != capacity || g.peelWidth != -width || g.peelHeight != -height) {
        f.glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGBA32F, width, height, capacity / 4, 0, GL_RGBA, GL_FLOAT,
                       g.layerUpload.data());
        f.glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        f.glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        g.layerCapacity = capacity;
        // Negative: the layers are this size but the peeling's keys and depth are not (it re-allocates them).
        g.peelWidth = -width;
        g.peelHeight = -height;
    } else {
        f.glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0, width, height, capacity / 4, GL_RGBA, GL_FLOAT,
                          g.layerUpload.data());
    }
    f.glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
    o.layers = int(std::min<std::uint32_t>(x.maxCount, std::uint32_t(m_maxLayers)));
    o.overflowPixels = 0;
    for (std::size_t n : overflow) o.overflowPixels += n;
    g.convexPass = false;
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
    if (g.occupancy.on) {
        g.slab.setUniformValue("uZNear", float(m_frame.origin.z + slab.zNear));
        g.slab.setUniformValue("uZFar", float(m_frame.origin.z + slab.zFar));
    }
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
