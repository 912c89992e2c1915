// SPDX-License-Identifier: BSD-3-Clause
#include "viewport.h"

#include "data/error.h"
#include "level_dock.h"
#include "render/gl_compositor.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <QSurfaceFormat>
#include <QTimer>
#include <QWheelEvent>

#include <glm/gtc/matrix_transform.hpp>

#include <chrono>
#include <cmath>
#include <numbers>

namespace slabcast {

namespace {
constexpr const char* kVertexShader = R"(#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
})";
// The compositor's frame is linear premultiplied RGBA: put it over the background, then encode as sRGB
// (the window's framebuffer is 8-bit sRGB without hardware conversion).
constexpr const char* kFragmentShader = R"(#version 330 core
uniform sampler2D frame;
uniform vec3 background;
uniform int hasFrame;
out vec4 colour;
float encode(float c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055; }
void main() {
    vec4 c = vec4(0.0);
    if (hasFrame != 0) {
        ivec2 size = textureSize(frame, 0);
        c = texelFetch(frame, clamp(ivec2(gl_FragCoord.xy), ivec2(0), size - 1), 0);
    }
    vec3 l = clamp(c.rgb + (1.0 - c.a) * background, 0.0, 1.0);
    colour = vec4(encode(l.r), encode(l.g), encode(l.b), 1.0);
})";
} // namespace

struct Viewport::GlState {
    QOpenGLShaderProgram program;
    QOpenGLVertexArrayObject vao;
    int width = 0;
    int height = 0;
};

Viewport::Viewport(QWidget* parent) : QOpenGLWidget(parent), m_wheelIdle(new QTimer(this)) {
    QSurfaceFormat format;
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    setFormat(format);
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(200, 150);
    m_settings.threads = 0;
    m_pipeline.setSettings(m_settings);
    m_wheelIdle->setSingleShot(true);
    m_wheelIdle->setInterval(300);
    connect(m_wheelIdle, &QTimer::timeout, this, &Viewport::endInteraction);
    m_camera.projection = Projection::Perspective;
}

Viewport::~Viewport() {
    makeCurrent();
    releaseGl();
    doneCurrent();
}

void Viewport::releaseGl() {
    m_compositor.reset();
    m_gl.reset();
}

void Viewport::contextDestroyed() {
    makeCurrent();
    releaseGl();
    doneCurrent();
}

void Viewport::initializeGL() {
    // Floating a dock or re-parenting recreates the context: free the GL objects with the old one.
    connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, &Viewport::contextDestroyed, Qt::UniqueConnection);
    releaseGl();
    try {
        auto compositor = std::make_unique<GlCompositor>();
        compositor->initialize();
        compositor->setWireframes(false, true);
        if (m_table) compositor->setTransferTable(m_table);
        auto gl = std::make_unique<GlState>();
        if (!gl->program.addShaderFromSourceCode(QOpenGLShader::Vertex, kVertexShader) ||
            !gl->program.addShaderFromSourceCode(QOpenGLShader::Fragment, kFragmentShader) || !gl->program.link())
            throw Error("viewport shader: " + gl->program.log().toStdString());
        gl->vao.create();
        m_compositor = std::move(compositor);
        m_gl = std::move(gl);
    } catch (const std::exception& e) {
        const QString message = tr("OpenGL 3.3 is not available: %1").arg(QString::fromStdString(e.what()));
        QMetaObject::invokeMethod(this, [this, message] { Q_EMIT renderFailed(message); }, Qt::QueuedConnection);
    }
}

void Viewport::resizeGL(int, int) {}

Bounds Viewport::dataBounds() const { return m_levels.empty() ? Bounds{} : m_levels.front()->bounds(); }

void Viewport::setLevels(std::vector<std::shared_ptr<const Volume>> levels, bool newData) {
    const Volume* drawn = m_lastLevel >= 0 && std::size_t(m_lastLevel) < m_levels.size() ? m_levels[std::size_t(m_lastLevel)].get() : nullptr;
    m_levels = std::move(levels);
    if (newData) {
        m_times.clear();
        m_field = 0;
        m_settings.clipBox.reset();
        m_pipeline.setSettings(m_settings);
        m_drawLevel = int(m_levels.size()) - 1; // coarsest first, then refine
        resetCamera();
    } else {
        // Keep drawing the same volume (its index moved when finer levels arrived), then refine.
        m_drawLevel = 0;
        for (std::size_t i = 0; i < m_levels.size(); ++i)
            if (m_levels[i].get() == drawn) m_drawLevel = int(i);
    }
    m_lastLevel = -1;
    update();
}

void Viewport::setField(int field) {
    if (m_levels.empty()) return;
    if (field < 0 || std::size_t(field) >= m_levels.front()->fields.size())
        throw RangeError("field " + std::to_string(field) + " outside [0, " +
                         std::to_string(m_levels.front()->fields.size()) + ")");
    m_field = std::size_t(field);
    m_times.clear();
    update();
}

void Viewport::setTransferFunction(const TransferFunction& tf) {
    m_table = std::make_shared<const TransferTable>(tf);
    m_pipeline.setTransferTable(m_table);
    if (m_compositor) {
        makeCurrent();
        m_compositor->setTransferTable(m_table);
        doneCurrent();
    }
    update();
}

void Viewport::setClipBox(const std::optional<Bounds>& box) {
    m_settings.clipBox = box;
    m_pipeline.setSettings(m_settings);
    m_times.clear(); // fewer points: the old times do not apply
    update();
}

void Viewport::setLevelChoice(bool autoLevel, int fixedLevel, double budgetSeconds) {
    m_auto = autoLevel;
    m_fixedLevel = fixedLevel;
    m_budget = budgetSeconds;
    if (m_auto && !m_interacting) m_drawLevel = std::max(0, m_lastLevel);
    update();
}

void Viewport::setBackground(const glm::dvec3& linearRgb) {
    m_background = linearRgb;
    update();
}

std::vector<double> Viewport::levelTimes() const {
    std::vector<double> out;
    for (const auto& level : m_levels) {
        const auto it = m_times.find(level.get());
        out.push_back(it == m_times.end() ? std::nan("") : it->second);
    }
    return out;
}

QString Viewport::renderer() const {
    return m_compositor ? QString::fromStdString(m_compositor->renderer()) : QString();
}

int Viewport::levelToDraw() {
    const int n = int(m_levels.size());
    if (!m_auto) return std::clamp(m_fixedLevel, 0, n - 1);
    if (m_interacting) {
        std::vector<std::size_t> points;
        for (const auto& level : m_levels) points.push_back(level->pointCount());
        m_drawLevel = chooseAutoLevel(levelTimes(), points, m_budget);
    }
    return std::clamp(m_drawLevel, 0, n - 1);
}

void Viewport::drawBackgroundOnly() {
    QOpenGLExtraFunctions* f = context()->extraFunctions();
    f->glClearColor(0, 0, 0, 1);
    f->glClear(GL_COLOR_BUFFER_BIT);
    if (!m_gl) return;
    m_gl->program.bind();
    m_gl->program.setUniformValue("hasFrame", 0);
    m_gl->program.setUniformValue("background", float(m_background.x), float(m_background.y), float(m_background.z));
    m_gl->vao.bind();
    f->glDrawArrays(GL_TRIANGLES, 0, 3);
    m_gl->vao.release();
    m_gl->program.release();
}

void Viewport::paintGL() {
    if (!m_compositor || !m_gl || m_levels.empty() || !m_table) {
        drawBackgroundOnly();
        return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const int level = levelToDraw();
    const int w = std::max(1, int(std::lround(width() * devicePixelRatioF())));
    const int h = std::max(1, int(std::lround(height() * devicePixelRatioF())));
    FrameStats stats;
    try {
        const auto& volume = m_levels[std::size_t(level)];
        if (m_pipeline.volume() != volume) m_pipeline.setVolume(volume, m_field);
        else m_pipeline.setField(m_field);
        if (w != m_gl->width || h != m_gl->height) {
            CompositorSettings cs;
            cs.width = w;
            cs.height = h;
            cs.background = m_background;
            m_compositor->setSettings(cs);
            m_gl->width = w;
            m_gl->height = h;
        }
        stats = m_pipeline.render(m_camera, *m_compositor);
    } catch (const std::exception& e) {
        const QString message = QString::fromStdString(e.what());
        QMetaObject::invokeMethod(this, [this, message] { Q_EMIT renderFailed(message); }, Qt::QueuedConnection);
        context()->extraFunctions()->glBindFramebuffer(GL_FRAMEBUFFER, defaultFramebufferObject());
        drawBackgroundOnly();
        return;
    }

    QOpenGLExtraFunctions* f = context()->extraFunctions();
    f->glBindFramebuffer(GL_FRAMEBUFFER, defaultFramebufferObject());
    f->glViewport(0, 0, w, h);
    f->glDisable(GL_DEPTH_TEST);
    f->glDisable(GL_BLEND);
    f->glActiveTexture(GL_TEXTURE0);
    f->glBindTexture(GL_TEXTURE_2D, m_compositor->texture());
    m_gl->program.bind();
    m_gl->program.setUniformValue("frame", 0);
    m_gl->program.setUniformValue("hasFrame", 1);
    m_gl->program.setUniformValue("background", float(m_background.x), float(m_background.y), float(m_background.z));
    m_gl->vao.bind();
    f->glDrawArrays(GL_TRIANGLES, 0, 3);
    m_gl->vao.release();
    m_gl->program.release();
    f->glBindTexture(GL_TEXTURE_2D, 0);

    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats.complete && !stats.reusedMeshes) m_times[m_levels[std::size_t(level)].get()] = stats.totalSeconds;
    m_lastLevel = level;
    Q_EMIT frameRendered(level, stats, seconds);

    // Refine one level per event-loop turn once the user has stopped; input in between takes precedence.
    if (m_auto && !m_interacting && level > 0 && !m_refineQueued) {
        m_refineQueued = true;
        QTimer::singleShot(0, this, [this] {
            m_refineQueued = false;
            if (m_interacting || !m_auto || m_drawLevel <= 0) return;
            --m_drawLevel;
            update();
        });
    }
}

// ---- navigation ----

void Viewport::setCamera(const Camera& camera) {
    camera.validate();
    m_camera = camera;
    update();
}

void Viewport::resetCamera() {
    m_camera = Camera::axisView(dataBounds(), ViewAxis::MinusZ, m_camera.projection, m_camera.viewAngle);
    update();
}

void Viewport::viewAlong(ViewAxis axis) {
    m_camera = Camera::axisView(dataBounds(), axis, m_camera.projection, m_camera.viewAngle);
    update();
}

void Viewport::viewIsometric() {
    m_camera = Camera::isometric(dataBounds(), m_camera.projection, m_camera.viewAngle);
    update();
}

void Viewport::toggleProjection() {
    const double halfAngle = m_camera.viewAngle * std::numbers::pi / 360.0;
    if (m_camera.projection == Projection::Perspective) {
        m_camera.parallelScale = m_camera.distance() * std::tan(halfAngle);
        m_camera.projection = Projection::Orthographic;
    } else {
        const double d = m_camera.parallelScale / std::tan(halfAngle);
        m_camera.eye = m_camera.centre - m_camera.viewDirection() * d;
        m_camera.projection = Projection::Perspective;
    }
    update();
}

void Viewport::rotateBy(double dx, double dy) {
    const double length = std::hypot(dx, dy);
    if (length == 0.0) return;
    const glm::dvec3 dir = m_camera.viewDirection();
    const glm::dvec3 right = glm::normalize(glm::cross(dir, m_camera.up));
    const glm::dvec3 up = glm::cross(right, dir);
    // The object turns with the mouse: a drag across the whole height turns it by half a turn.
    const double angle = length / std::max(1, height()) * std::numbers::pi;
    const glm::dvec3 axis = glm::normalize(up * dx + right * dy);
    const glm::dmat3 objectRotation = glm::dmat3(glm::rotate(glm::dmat4(1.0), angle, axis));
    const glm::dmat3 cameraRotation = glm::transpose(objectRotation);
    m_camera.eye = m_camera.centre + cameraRotation * (m_camera.eye - m_camera.centre);
    m_camera.up = cameraRotation * up;
    update();
}

void Viewport::panBy(double dx, double dy) {
    const glm::dvec3 dir = m_camera.viewDirection();
    const glm::dvec3 right = glm::normalize(glm::cross(dir, m_camera.up));
    const glm::dvec3 up = glm::cross(right, dir);
    const double halfHeight = m_camera.projection == Projection::Orthographic
                                  ? m_camera.parallelScale
                                  : m_camera.distance() * std::tan(m_camera.viewAngle * std::numbers::pi / 360.0);
    const double perPixel = 2.0 * halfHeight / std::max(1, height());
    const glm::dvec3 offset = (-dx * right + dy * up) * perPixel;
    m_camera.eye += offset;
    m_camera.centre += offset;
    update();
}

void Viewport::zoomBy(double factor) {
    if (!(factor > 0.0) || !std::isfinite(factor)) return;
    if (m_camera.projection == Projection::Orthographic) m_camera.parallelScale *= factor;
    else m_camera.eye = m_camera.centre + (m_camera.eye - m_camera.centre) * factor;
    update();
}

void Viewport::beginInteraction() { m_interacting = true; }

void Viewport::endInteraction() {
    if (!m_interacting) return;
    m_interacting = false;
    update(); // draws the level Auto chose once more, then refines
}

void Viewport::mousePressEvent(QMouseEvent* event) {
    m_lastMouse = event->position().toPoint();
    m_dragButton = event->button();
    m_panning = event->button() == Qt::MiddleButton ||
                (event->button() == Qt::LeftButton && (event->modifiers() & Qt::ShiftModifier));
    // An orthographic pan re-uses the meshes: no reason to drop to a coarser level.
    if (!m_panning || m_camera.projection == Projection::Perspective) beginInteraction();
    event->accept();
}

void Viewport::mouseMoveEvent(QMouseEvent* event) {
    if (m_dragButton == Qt::NoButton) return;
    const QPoint p = event->position().toPoint();
    const QPoint d = p - m_lastMouse;
    m_lastMouse = p;
    if (m_panning) panBy(d.x(), d.y());
    else if (m_dragButton == Qt::LeftButton) rotateBy(d.x(), d.y());
    event->accept();
}

void Viewport::mouseReleaseEvent(QMouseEvent* event) {
    if (event->button() != m_dragButton) return;
    m_dragButton = Qt::NoButton;
    endInteraction();
    event->accept();
}

void Viewport::wheelEvent(QWheelEvent* event) {
    const double steps = event->angleDelta().y() / 120.0;
    if (steps == 0.0) return;
    if (m_camera.projection == Projection::Perspective) {
        beginInteraction();
        m_wheelIdle->start();
    }
    zoomBy(std::pow(0.85, steps));
    event->accept();
}

void Viewport::keyPressEvent(QKeyEvent* event) {
    const bool minus = event->modifiers() & Qt::ShiftModifier;
    switch (event->key()) {
    case Qt::Key_R: resetCamera(); break;
    case Qt::Key_X: viewAlong(minus ? ViewAxis::MinusX : ViewAxis::PlusX); break;
    case Qt::Key_Y: viewAlong(minus ? ViewAxis::MinusY : ViewAxis::PlusY); break;
    case Qt::Key_Z: viewAlong(minus ? ViewAxis::MinusZ : ViewAxis::PlusZ); break;
    case Qt::Key_I: viewIsometric(); break;
    case Qt::Key_O: toggleProjection(); break;
    default: QOpenGLWidget::keyPressEvent(event); return;
    }
    event->accept();
}

} // namespace slabcast
