// SPDX-License-Identifier: BSD-3-Clause
#include "viewport.h"

#include "data/boundary_surface.h"

#include "data/error.h"
#include "level_dock.h"
#include "render/gl_compositor.h"

#include <QGestureEvent>
#include <QKeyEvent>
#include <QNativeGestureEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <QPainter>
#include <QSurfaceFormat>
#include <QTimer>
#include <QWheelEvent>

#include <glm/gtc/matrix_transform.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <numbers>
#include <stop_token>
#include <string>
#include <thread>

namespace slabcast {

namespace {
constexpr const char* kVertexShader = R"(#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
})";
// The compositor's frame is premultiplied RGBA in the transfer function's own colour values: put it over the
// background and show the result as it is, with no sRGB encode, as ParaView does (it blends colours and the
// background as display values; issue 17). slabcast-cli render's PNG holds the same values.
constexpr const char* kFragmentShader = R"(#version 330 core
uniform sampler2D frame;
uniform vec3 background;
uniform int hasFrame;
uniform vec2 target; // the viewport's size in pixels
out vec4 colour;
void main() {
    vec4 c = vec4(0.0);
    if (hasFrame != 0) {
        ivec2 size = textureSize(frame, 0);
        if (size == ivec2(target)) c = texelFetch(frame, clamp(ivec2(gl_FragCoord.xy), ivec2(0), size - 1), 0);
        else c = texture(frame, gl_FragCoord.xy / target); // a navigation frame at reduced resolution
    }
    colour = vec4(clamp(c.rgb + (1.0 - c.a) * background, 0.0, 1.0), 1.0);
})";
} // namespace

struct Viewport::GlState {
    QOpenGLShaderProgram program;
    QOpenGLVertexArrayObject vao;
    int width = 0;
    int height = 0;
};

// ---- the worker: meshes frames off the GUI thread into a buffer ----

/// One complete frame as the pipeline delivered it: every MeshedSlab with its owner, which keeps the
/// pipeline's buffers alive and unchanged (the pipeline copies on write), so the frame costs no copy of the
/// meshes: at rest the viewport and the pipeline share one.
struct Viewport::BufferedFrame {
    FrameInfo info;
    std::vector<MeshedSlab> slabs;
    FrameStats stats;
    int level = 0;
    const Volume* volume = nullptr;
    std::uint64_t generation = 0;
    std::chrono::steady_clock::time_point requested{};
    int divisor = 1; ///< composited at 1/divisor of the viewport's resolution per side (navigation)
    /// A frame that re-used meshes, arriving before the GUI took the frame of the same level that meshed them:
    /// that frame's meshing time (Auto's first estimate for the level), NaN otherwise.
    double supersededMeshSeconds = std::numeric_limits<double>::quiet_NaN();
};

namespace {
/// Everything one worker frame needs, copied from the GUI thread's state when the frame is requested.
struct FrameRequest {
    std::uint64_t generation = 0;
    Camera camera;
    std::shared_ptr<const Volume> volume;
    std::size_t field = 0;
    PipelineSettings settings;
    std::shared_ptr<const TransferTable> table;
    int level = 0;
    std::chrono::steady_clock::time_point requested{};
    /// A navigation frame (Auto, the user dragging): a later navigation request does not stop it before it
    /// has run for `patience` seconds (it will be done soon; stopping every frame at each mouse move would
    /// show nothing until the user lets go), it waits behind it instead.
    bool interactive = false;
    double patience = 0.0;
    /// False: the frame in flight runs to its end (it stays useful, e.g. a transfer-function edit only
    /// changes the culling, which the queued frame redoes from the cached meshes at once).
    bool stopInFlight = true;
    int divisor = 1; ///< see BufferedFrame::divisor
};
} // namespace

/// Owns the FramePipeline (used by its thread only: the settings, volume and table travel with each request
/// and are set between frames) and the thread. submit() replaces any queued request and stops the frame in
/// flight, so only the last requested view is meshed. A complete frame is swapped into the "ready" buffer
/// and announced through `onFrame` (called on the worker thread); a failure through `onError`.
class Viewport::Worker : private SlabConsumer {
  public:
    Worker(std::function<void()> onFrame, std::function<void(std::string)> onError)
        : m_onFrame(std::move(onFrame)), m_onError(std::move(onError)),
          m_writing(std::make_unique<BufferedFrame>()), m_ready(std::make_unique<BufferedFrame>()),
          m_thread([this] { run(); }) {}

    /// Stops the frame in flight (within milliseconds) and joins the thread.
    ~Worker() override {
        {
            std::lock_guard lock(m_mutex);
            m_quit = true;
            m_pending.reset();
            m_stop.request_stop();
        }
        m_wake.notify_all();
        m_thread.join();
    }
    Worker(const Worker&) = delete;
    Worker& operator=(const Worker&) = delete;

    /// Queues `request` in place of any queued one and asks the frame in flight to stop (unless both are
    /// navigation frames and the one in flight is younger than the request's patience). Never blocks on a
    /// frame (the lock is held only to swap small state).
    void submit(FrameRequest request) {
        {
            std::lock_guard lock(m_mutex);
            const double age =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - m_runningSince).count();
            const bool wait = !request.stopInFlight ||
                              (request.interactive && m_runningInteractive && age < m_runningPatience);
            m_pending = std::move(request);
            if (m_running && !wait) m_stop.request_stop();
        }
        m_wake.notify_all();
    }

    /// See Viewport::setFrameStartHookForTesting.
    void setFrameStartHook(std::function<void(int level)> hook) {
        std::lock_guard lock(m_mutex);
        m_frameStartHook = std::move(hook);
    }

    /// A request queued or meshing, or a complete frame not yet taken.
    bool busy() const {
        std::lock_guard lock(m_mutex);
        return m_pending.has_value() || m_running || m_readyFresh;
    }

    /// Swaps the latest complete frame into `display` (which hands its buffers back for re-use); false
    /// when no new frame arrived since the last call.
    bool take(std::unique_ptr<BufferedFrame>& display) {
        std::vector<MeshedSlab> previous; // the frame `display` showed: released after the lock
        std::lock_guard lock(m_mutex);
        if (!m_readyFresh) return false;
        if (!display) display = std::make_unique<BufferedFrame>();
        std::swap(display, m_ready);
        m_readyFresh = false;
        previous.swap(m_ready->slabs);
        return true;
    }

  private:
    void run() {
        std::unique_lock lock(m_mutex);
        for (;;) {
            m_wake.wait(lock, [this] { return m_quit || m_pending.has_value(); });
            if (m_quit) return;
            FrameRequest request = std::move(*m_pending);
            m_pending.reset();
            m_stop = std::stop_source();
            const std::stop_token token = m_stop.get_token();
            m_running = true;
            m_runningInteractive = request.interactive;
            m_runningPatience = request.patience;
            m_runningSince = std::chrono::steady_clock::now();
            const std::function<void(int)> startHook = m_frameStartHook;
            lock.unlock();
            if (startHook) startHook(request.level); // may hold the frame here (tests); it counts as in flight

            bool delivered = false;
            std::string error;
            try {
                if (m_pipeline.volume() != request.volume) m_pipeline.setVolume(request.volume, request.field);
                else m_pipeline.setField(request.field);
                m_pipeline.setSettings(request.settings);
                m_pipeline.setTransferTable(request.table);
                const FrameStats stats = m_pipeline.render(request.camera, *this, token);
                if (stats.complete) {
                    m_writing->stats = stats;
                    m_writing->level = request.level;
                    m_writing->volume = request.volume.get();
                    m_writing->generation = request.generation;
                    m_writing->requested = request.requested;
                    m_writing->divisor = request.divisor;
                    delivered = true;
                }
            } catch (const std::exception& e) {
                error = e.what();
            }

            lock.lock();
            m_running = false;
            if (delivered) {
                m_writing->supersededMeshSeconds = std::numeric_limits<double>::quiet_NaN();
                if (m_readyFresh && m_ready->volume == m_writing->volume && m_writing->stats.reusedMeshes)
                    m_writing->supersededMeshSeconds = m_ready->stats.reusedMeshes ? m_ready->supersededMeshSeconds
                                                                                   : m_ready->stats.totalSeconds;
                std::swap(m_writing, m_ready);
                m_readyFresh = true;
            }
            const bool idle = !m_pending.has_value();
            lock.unlock();
            // A frame the GUI did not take, or a cancelled one: let the pipeline have its buffers back.
            m_writing->slabs.clear();
            if (idle) m_pipeline.releaseWorkingMemory();
            if (delivered) m_onFrame();
            if (!error.empty()) m_onError(error);
            lock.lock();
        }
    }

    void beginFrame(const FrameInfo& frame) override {
        m_writing->info = frame;
        m_writing->slabs.clear();
    }
    void consumeSlab(const MeshedSlab& slab) override { m_writing->slabs.push_back(slab); }
    void endFrame(bool) override {}

    std::function<void()> m_onFrame;
    std::function<void(std::string)> m_onError;
    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    std::optional<FrameRequest> m_pending;
    std::function<void(int level)> m_frameStartHook; ///< under m_mutex
    bool m_running = false;
    bool m_runningInteractive = false;
    double m_runningPatience = 0.0;
    std::chrono::steady_clock::time_point m_runningSince{};
    bool m_quit = false;
    bool m_readyFresh = false;
    std::stop_source m_stop;
    std::unique_ptr<BufferedFrame> m_writing; ///< worker thread only
    std::unique_ptr<BufferedFrame> m_ready;   ///< under m_mutex
    FramePipeline m_pipeline;                 ///< worker thread only
    std::thread m_thread;                     ///< last: starts once everything above exists
};

Viewport::Viewport(QWidget* parent) : QOpenGLWidget(parent), m_wheelIdle(new QTimer(this)) {
    QSurfaceFormat format;
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    setFormat(format);
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(200, 150);
    m_settings.threads = 0;
    grabGesture(Qt::PinchGesture);
    m_wheelIdle->setSingleShot(true);
    m_wheelIdle->setInterval(300);
    connect(m_wheelIdle, &QTimer::timeout, this, &Viewport::endInteraction);
    m_camera.projection = Projection::Perspective;
    // The callbacks run on the worker thread: they only post to this object's (GUI) thread. Posted calls
    // still queued when the viewport is destroyed are dropped with it.
    m_worker = std::make_unique<Worker>(
        [this] { QMetaObject::invokeMethod(this, [this] { frameArrived(); }, Qt::QueuedConnection); },
        [this](std::string error) {
            const QString message = QString::fromStdString(error);
            QMetaObject::invokeMethod(this, [this, message] { Q_EMIT renderFailed(message); }, Qt::QueuedConnection);
        });
}

Viewport::~Viewport() {
    m_worker.reset(); // the only wait on the worker: stops the frame in flight and joins
    // QOpenGLWidget's destructor destroys the context after this one has run: its aboutToBeDestroyed must not
    // reach contextDestroyed() of a Viewport that is gone (UBSan found the call through a destroyed object).
    if (QOpenGLContext* c = context())
        disconnect(c, &QOpenGLContext::aboutToBeDestroyed, this, &Viewport::contextDestroyed);
    makeCurrent();
    releaseGl();
    doneCurrent();
}

void Viewport::releaseGl() {
    m_compositor.reset();
    m_gl.reset();
    m_compositeDirty = true;
    m_compositing = false;
    m_hasImage = false;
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
        compositor->setWireframes(m_showBoundingBox, true);
        compositor->setBoundary(m_occupancy ? m_boundary : nullptr);
        if (m_table) compositor->setTransferTable(m_table);
        auto gl = std::make_unique<GlState>();
        if (!gl->program.addShaderFromSourceCode(QOpenGLShader::Vertex, kVertexShader) ||
            !gl->program.addShaderFromSourceCode(QOpenGLShader::Fragment, kFragmentShader) || !gl->program.link())
            throw Error("viewport shader: " + gl->program.log().toStdString());
        gl->vao.create();
        m_compositor = std::move(compositor);
        m_gl = std::move(gl);
        m_compositeDirty = true;
    } catch (const std::exception& e) {
        const QString message = tr("OpenGL 3.3 is not available: %1").arg(QString::fromStdString(e.what()));
        QMetaObject::invokeMethod(this, [this, message] { Q_EMIT renderFailed(message); }, Qt::QueuedConnection);
    }
}

void Viewport::resizeGL(int, int) {}

double Viewport::aspect() const { return height() > 0 ? double(width()) / double(height()) : 1.0; }

Bounds Viewport::dataBounds() const { return m_levels.empty() ? Bounds{} : m_levels.front()->bounds(); }

void Viewport::setLevels(std::vector<std::shared_ptr<const Volume>> levels, bool newData) {
    m_levels = std::move(levels);
    if (newData) {
        m_times.clear();
        m_compositeCostPerPixel.clear();
        m_navigationDivisor = 1;
        m_field = 0;
        m_settings.clipBox.reset();
        if (!m_levels.empty() && !m_levels.front()->fields.empty())
            m_legend.setTitle(QString::fromStdString(m_levels.front()->fields.front().name));
        m_drawLevel = int(m_levels.size()) - 1; // coarsest first, then refine
        resetCamera();
    } else {
        // Keep drawing the same volume (its index moved when finer levels arrived), then refine.
        m_drawLevel = 0;
        for (std::size_t i = 0; i < m_levels.size(); ++i)
            if (m_levels[i].get() == m_drawnVolume) m_drawLevel = int(i);
    }
    m_lastLevel = -1;
    for (std::size_t i = 0; i < m_levels.size(); ++i)
        if (m_levels[i].get() == m_drawnVolume) m_lastLevel = int(i);
    requestFrame();
}

void Viewport::setField(int field) {
    if (m_levels.empty()) return;
    if (field < 0 || std::size_t(field) >= m_levels.front()->fields.size())
        throw RangeError("field " + std::to_string(field) + " outside [0, " +
                         std::to_string(m_levels.front()->fields.size()) + ")");
    m_field = std::size_t(field);
    m_legend.setTitle(QString::fromStdString(m_levels.front()->fields[m_field].name));
    m_times.clear();
    requestFrame();
}

void Viewport::setTransferFunction(const TransferFunction& tf) {
    const auto previous = m_table;
    m_table = std::make_shared<const TransferTable>(tf);
    m_legend.setTransferFunction(tf);
    m_tf = tf;
    if (m_compositor) {
        makeCurrent();
        m_compositor->setTransferTable(m_table);
        doneCurrent();
    }
    // The buffered frame is redrawn with the new table at once (its meshes do not depend on the table).
    // Its culling does, on the opacity only: when that changed, a worker frame re-delivers the cached
    // meshes culled anew (fast) and replaces it.
    m_compositeDirty = true;
    update();
    // The frame in flight is not stopped: its meshes stay good, and the queued frame re-culls them.
    if (!previous || previous->opacityKey() != m_table->opacityKey()) requestFrame(false);
}

void Viewport::setClipBox(const std::optional<Bounds>& box) {
    m_settings.clipBox = box;
    m_times.clear(); // fewer points: the old times do not apply
    requestFrame();
}

void Viewport::setReducedResolutionWhileNavigating(bool on) {
    m_reduceWhileNavigating = on;
    m_navigationDivisor = 1;
}

int Viewport::navigationDivisorFor(const Volume* level) {
    if (!m_reduceWhileNavigating) return 1;
    // The level's cost per pixel, or the highest measured of any level (on the safe side) before its first.
    double cost = 0.0;
    if (const auto it = m_compositeCostPerPixel.find(level); it != m_compositeCostPerPixel.end()) cost = it->second;
    else
        for (const auto& [volume, c] : m_compositeCostPerPixel) cost = std::max(cost, c);
    if (!(cost > 0.0)) return m_navigationDivisor;
    const double pixels = width() * devicePixelRatioF() * height() * devicePixelRatioF();
    const auto estimate = [&](int d) { return cost * pixels / double(d * d); };
    // A quarter of the budget for the composite: the rest goes to meshing and to what a frame waits for
    // besides (the paint, the window's swap: about 15 ms on llvmpipe under Xvfb, measured with
    // navigation_bench). Coarser as soon as it does not fit; finer only when the finer one fits with room to
    // spare (a sixth of the budget), so that the divisor does not flip from frame to frame.
    int& d = m_navigationDivisor;
    while (d < kMaxNavigationDivisor && estimate(d) > m_budget / 4.0) d *= 2;
    while (d > 1 && estimate(d / 2) <= m_budget / 6.0) d /= 2;
    return d;
}

void Viewport::setLevelChoice(bool autoLevel, int fixedLevel, double budgetSeconds) {
    setLevelChoice(autoLevel, fixedLevel, budgetSeconds, m_refineCap);
}

void Viewport::setLevelChoice(bool autoLevel, int fixedLevel, double budgetSeconds, int refineCap) {
    if (refineCap < 0) throw RangeError("refinement cap " + std::to_string(refineCap) + " outside [0, inf)");
    m_auto = autoLevel;
    m_fixedLevel = fixedLevel;
    m_budget = budgetSeconds;
    m_refineCap = refineCap;
    if (m_auto && !m_interacting) m_drawLevel = std::max({0, m_lastLevel, refineCap});
    requestFrame();
}

void Viewport::setShowBoundingBox(bool on) {
    if (on == m_showBoundingBox) return;
    m_showBoundingBox = on;
    if (m_compositor) {
        makeCurrent();
        m_compositor->setWireframes(m_showBoundingBox, true);
        doneCurrent();
    }
    m_compositeDirty = true; // the buffered frame is composited again, with or without the box
    update();
}

void Viewport::setBoundary(std::shared_ptr<const BoundarySurface> surface) {
    m_boundary = std::move(surface);
    applyBoundary();
}

void Viewport::setOccupancy(bool on) {
    if (on == m_occupancy) return;
    m_occupancy = on;
    applyBoundary();
}

void Viewport::setPictureSettings(const SlicingParameters& slicing, BoundaryMode boundary,
                                  Classification classification) {
    slicing.validate();
    m_settings.slicing = slicing;
    m_settings.boundary = boundary;
    m_classification = classification;
    m_times.clear(); // other meshes: the old times do not apply
    m_compositeDirty = true;
    requestFrame();
}

void Viewport::applyBoundary() {
    // With the occupancy each slab's mesh covers the box within its whole depth; the occupancy trims it.
    const bool cover = m_occupancy && m_boundary && m_boundary->usable();
    if (cover != m_settings.coverSlabDepth) {
        m_settings.coverSlabDepth = cover;
        m_times.clear();
        requestFrame();
    }
    if (m_compositor) {
        makeCurrent();
        m_compositor->setBoundary(m_occupancy ? m_boundary : nullptr);
        doneCurrent();
    }
    m_compositeDirty = true; // the buffered frame is composited again, with or without it
    update();
}

void Viewport::setBackground(const glm::dvec3& rgb) {
    m_background = rgb;
    m_legend.setBackground(QColor::fromRgbF(float(rgb.x), float(rgb.y), float(rgb.z)));
    update();
}

void Viewport::setShowColorLegend(bool on) {
    if (on == m_showLegend) return;
    m_showLegend = on;
    update();
}

QRectF Viewport::projectedDataRect() const {
    const QRectF all(0, 0, width(), height());
    if (m_levels.empty() || width() <= 0 || height() <= 0) return all;
    const Bounds box = m_settings.clipBox ? *m_settings.clipBox : m_levels.front()->bounds();
    const NearFar nf = m_camera.nearFar(box);
    const glm::dmat4 pv = m_camera.projectionMatrix(double(width()) / height(), nf.nearDistance, nf.farDistance) *
                          m_camera.viewMatrix();
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (int c = 0; c < 8; ++c) {
        const glm::dvec4 p = pv * glm::dvec4(c & 1 ? box.max.x : box.min.x, c & 2 ? box.max.y : box.min.y,
                                             c & 4 ? box.max.z : box.min.z, 1.0);
        if (p.w <= 0.0) return all; // a corner behind the eye: the data may be anywhere
        const double x = (p.x / p.w * 0.5 + 0.5) * width(), y = (0.5 - p.y / p.w * 0.5) * height();
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    return QRectF(QPointF(x0, y0), QPointF(x1, y1)).intersected(all);
}

void Viewport::paintColorLegend() {
    m_legendRect = {};
    if (!m_showLegend || m_levels.empty() || !m_table) return;
    m_legend.setFont(font());
    m_legend.setLocale(locale());
    const QRectF data = projectedDataRect();
    const ColorLegend::Placement where = m_legend.placement(size(), data);
    {
        QPainter painter(this);
        m_legend.paint(painter, where, QRectF(where.frame).intersects(data));
    }
    m_legendRect = where.frame;
    // QPainter leaves its GL state behind; the compositor and the frame's drawing set what they use, but not
    // these.
    QOpenGLExtraFunctions* f = context()->extraFunctions();
    f->glDisable(GL_SCISSOR_TEST);
    f->glDisable(GL_STENCIL_TEST);
    f->glUseProgram(0);
    f->glBindVertexArray(0);
    f->glBindBuffer(GL_ARRAY_BUFFER, 0);
    f->glActiveTexture(GL_TEXTURE0);
    f->glBindTexture(GL_TEXTURE_2D, 0);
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

void Viewport::setFrameStartHookForTesting(std::function<void(int level)> hook) {
    m_worker->setFrameStartHook(std::move(hook));
}

void Viewport::setCompositeChunkSecondsForTesting(double seconds) { m_compositeChunkSeconds = seconds; }

bool Viewport::framePending() const { return m_submitQueued || m_displayFresh || (m_worker && m_worker->busy()); }

int Viewport::levelToDraw() {
    const int n = int(m_levels.size());
    if (!m_auto) return std::clamp(m_fixedLevel, 0, n - 1);
    if (m_interacting) {
        std::vector<std::size_t> points;
        for (const auto& level : m_levels) points.push_back(level->pointCount());
        m_drawLevel = chooseAutoLevel(levelTimes(), points, m_budget);
    }
    // Never finer than the cap (clamped to the coarsest level there is).
    m_drawLevel = std::max(m_drawLevel, std::min(m_refineCap, n - 1));
    return std::clamp(m_drawLevel, 0, n - 1);
}

void Viewport::requestFrame(bool stopInFlight) {
    update();
    m_submitStops = m_submitStops || stopInFlight;
    if (m_submitQueued) return;
    m_submitQueued = true;
    // At the next event-loop turn: a burst of changes (a slider drag, several setters in a row) is one frame.
    QMetaObject::invokeMethod(this, [this] { submitFrame(); }, Qt::QueuedConnection);
}

void Viewport::submitFrame() {
    m_submitQueued = false;
    const bool stop = m_submitStops;
    m_submitStops = false;
    if (m_levels.empty() || !m_table || !m_worker) return;
    FrameRequest request;
    request.level = levelToDraw();
    request.generation = ++m_requested;
    request.camera = m_camera;
    request.volume = m_levels[std::size_t(request.level)];
    request.field = std::min(m_field, request.volume->fields.empty() ? 0 : request.volume->fields.size() - 1);
    request.settings = m_settings;
    // Coherent frames (kept slabs, re-meshed cheaply) while the user drags; the frames after the user lets
    // go are re-sliced (FramePipeline re-slices a re-used coherent frame when they are off).
    request.settings.coherentFrames = m_interacting;
    request.table = m_table;
    request.requested = std::chrono::steady_clock::now();
    request.interactive = m_auto && m_interacting;
    request.divisor = request.interactive ? navigationDivisorFor(request.volume.get()) : 1;
    // Twice what the frame should take: the budget, or the level's last time when that is longer (the
    // coarsest level may not fit the budget).
    const auto known = m_times.find(request.volume.get());
    request.patience = 2.0 * std::max(m_budget, known == m_times.end() ? 0.0 : known->second);
    request.stopInFlight = stop;
    m_worker->submit(std::move(request));
}

void Viewport::frameArrived() {
    if (!m_worker || !m_worker->take(m_display)) return;
    const BufferedFrame& f = *m_display;
    // Until a frame of this level is shown (paintGL records the whole wait then), its meshing time.
    if (f.stats.complete && !f.stats.reusedMeshes) m_times.try_emplace(f.volume, f.stats.totalSeconds);
    else if (f.stats.complete && std::isfinite(f.supersededMeshSeconds)) m_times.try_emplace(f.volume, f.supersededMeshSeconds);
    m_displayFresh = true;
    m_compositeDirty = true;
    update();
    // Refine one level per frame once the user has stopped; input in between takes precedence (it submits a
    // newer frame, and this one's refinement is skipped).
    int index = -1;
    for (std::size_t i = 0; i < m_levels.size(); ++i)
        if (m_levels[i].get() == f.volume) index = int(i);
    if (f.generation == m_requested && m_auto && !m_interacting && index > std::min(m_refineCap, int(m_levels.size()) - 1) &&
        index == m_drawLevel) {
        --m_drawLevel;
        requestFrame();
    }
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

bool Viewport::compositeChunk() {
    const auto t0 = std::chrono::steady_clock::now();
    const BufferedFrame& f = *m_display;
    if (m_compositeDirty || !m_compositing) {
        // A newer frame, table or size restarts the composite (the one open is dropped).
        m_compositor->beginFrame(f.info);
        m_compositing = true;
        m_compositeDirty = false;
        m_compositeNext = 0;
        m_compositeSeconds = 0.0;
        m_compositePaints = 0;
    } else {
        m_compositor->resumeFrame(); // QOpenGLWidget bound its own framebuffer since the last chunk
    }
    ++m_compositePaints;
    const auto spent = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    while (m_compositeNext < f.slabs.size()) {
        m_compositor->consumeSlab(f.slabs[m_compositeNext++]);
        if (spent() >= m_compositeChunkSeconds) break;
    }
    const bool done = m_compositeNext >= f.slabs.size();
    if (done) {
        m_compositor->endFrame(true);
        m_compositing = false;
        m_hasImage = true;
        // A software GL rasterizes asynchronously: wait for it, so that the cost measured is the composite's.
        context()->extraFunctions()->glFinish();
        const double pixels = double(m_gl->width) * double(m_gl->height);
        m_compositeCostPerPixel[f.volume] = (m_compositeSeconds + spent()) / pixels;
    } else {
        // Make sure the draws were issued, so that the time measured is the work and the next chunk does not
        // pile onto this one's.
        context()->extraFunctions()->glFinish();
    }
    m_compositeSeconds += spent();
    return done;
}

void Viewport::paintGL() {
    if (!m_compositor || !m_gl || m_levels.empty() || !m_table || !m_display) {
        drawBackgroundOnly();
        return;
    }
    const int w = std::max(1, int(std::lround(width() * devicePixelRatioF())));
    const int h = std::max(1, int(std::lround(height() * devicePixelRatioF())));
    // A navigation frame may be composited at a fraction of the resolution (navigationDivisorFor).
    const int divisor = std::max(1, m_display->divisor);
    const int cw = (w + divisor - 1) / divisor;
    const int ch = (h + divisor - 1) / divisor;
    bool fresh = false;
    try {
        if (cw != m_gl->width || ch != m_gl->height || m_compositor->settings().classification != m_classification) {
            CompositorSettings cs;
            cs.width = cw;
            cs.height = ch;
            cs.background = m_background;
            cs.classification = m_classification;
            m_compositor->setSettings(cs);
            m_gl->width = cw;
            m_gl->height = ch;
            m_compositeDirty = true;
        }
        // Compositing a buffered frame costs an upload and a draw per slab, no meshing: done whenever the
        // frame, the table or the size changed, in chunks of kCompositeChunkSeconds per paint (with a software
        // GL a multi-million-point frame takes seconds); until it is done each paint shows the last complete
        // image, and asks for the next paint after the event loop has turned. Other paints (exposes) only show
        // the texture again.
        if (m_compositeDirty || m_compositing) {
            if (compositeChunk()) {
                fresh = m_displayFresh;
                m_displayFresh = false;
            } else {
                QMetaObject::invokeMethod(this, [this] { update(); }, Qt::QueuedConnection);
            }
        }
    } catch (const std::exception& e) {
        const QString message = QString::fromStdString(e.what());
        QMetaObject::invokeMethod(this, [this, message] { Q_EMIT renderFailed(message); }, Qt::QueuedConnection);
        m_compositing = false;
        m_displayFresh = false;
        context()->extraFunctions()->glBindFramebuffer(GL_FRAMEBUFFER, defaultFramebufferObject());
        drawBackgroundOnly();
        return;
    }
    if (!m_hasImage) { // the first composite is not done yet: nothing to show but the background
        context()->extraFunctions()->glBindFramebuffer(GL_FRAMEBUFFER, defaultFramebufferObject());
        context()->extraFunctions()->glViewport(0, 0, w, h);
        context()->extraFunctions()->glDisable(GL_DEPTH_TEST);
        context()->extraFunctions()->glDisable(GL_BLEND);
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
    // Linear: a reduced frame (possibly still the one shown while a full-size composite runs) is scaled up
    // smoothly; a full-size one is read with texelFetch, which ignores the filter.
    f->glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    f->glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    m_gl->program.bind();
    m_gl->program.setUniformValue("frame", 0);
    m_gl->program.setUniformValue("hasFrame", 1);
    m_gl->program.setUniformValue("target", float(w), float(h));
    m_gl->program.setUniformValue("background", float(m_background.x), float(m_background.y), float(m_background.z));
    m_gl->vao.bind();
    f->glDrawArrays(GL_TRIANGLES, 0, 3);
    m_gl->vao.release();
    m_gl->program.release();
    f->glBindTexture(GL_TEXTURE_2D, 0);
    paintColorLegend();

    if (!fresh) return;
    const BufferedFrame& frame = *m_display;
    m_drawnCamera = frame.info.camera;
    m_drawnVolume = frame.volume;
    m_lastDivisor = divisor;
    m_lastLevel = -1;
    for (std::size_t i = 0; i < m_levels.size(); ++i)
        if (m_levels[i].get() == frame.volume) m_lastLevel = int(i);
    if (m_lastLevel < 0) return; // a frame of data replaced meanwhile: shown, but not reported
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - frame.requested).count();
    // Auto's yardstick is what the user waits for: from the request to the picture, meshing, compositing and
    // any wait between them included (measured: about 15 ms of it is neither, on llvmpipe under Xvfb).
    if (frame.stats.complete && !frame.stats.reusedMeshes) m_times[frame.volume] = seconds;
    FrameStats stats = frame.stats;
    stats.consumeSeconds += m_compositeSeconds; // the copy into the buffer (worker) + the GL composite (here)
    const OccupancyStats occupancy = m_compositor->occupancyStats();
    stats.occupancyLayers = occupancy.layers;
    stats.occupancyOverflowPixels = occupancy.overflowPixels;
    stats.occupancySeconds = occupancy.seconds;
    Q_EMIT frameRendered(m_lastLevel, stats, seconds);
    if (!framePending()) Q_EMIT idle();
}

// ---- navigation ----

void Viewport::setCamera(const Camera& camera) {
    camera.validate();
    m_camera = camera;
    requestFrame();
}

void Viewport::resetCamera() {
    m_camera = Camera::axisView(dataBounds(), ViewAxis::MinusZ, m_camera.projection, m_camera.viewAngle, aspect());
    requestFrame();
}

void Viewport::viewAlong(ViewAxis axis) {
    m_camera = Camera::axisView(dataBounds(), axis, m_camera.projection, m_camera.viewAngle, aspect());
    requestFrame();
}

void Viewport::viewIsometric() {
    m_camera = Camera::isometric(dataBounds(), m_camera.projection, m_camera.viewAngle, aspect());
    requestFrame();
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
    requestFrame();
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
    requestFrame();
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
    requestFrame();
}

void Viewport::zoomBy(double factor) {
    if (!(factor > 0.0) || !std::isfinite(factor)) return;
    if (m_camera.projection == Projection::Orthographic) m_camera.parallelScale *= factor;
    else m_camera.eye = m_camera.centre + (m_camera.eye - m_camera.centre) * factor;
    requestFrame();
}

void Viewport::beginInteraction() { m_interacting = true; }

void Viewport::endInteraction() {
    if (!m_interacting) return;
    m_interacting = false;
    requestFrame(); // draws the level Auto chose once more (re-using its meshes), then refines
}

void Viewport::mousePressEvent(QMouseEvent* event) {
    m_lastMouse = event->position().toPoint();
    m_pressAt = m_lastMouse;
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
    else if (m_dragButton == Qt::RightButton) zoomBy(std::pow(1.01, d.y())); // as ParaView: up zooms in
    event->accept();
}

void Viewport::mouseReleaseEvent(QMouseEvent* event) {
    if (event->button() != m_dragButton) return;
    m_dragButton = Qt::NoButton;
    endInteraction();
    event->accept();
    // A click, not a drag: read the data under the cursor.
    const QPoint at = event->position().toPoint();
    if (event->button() == Qt::LeftButton && !m_panning && (at - m_pressAt).manhattanLength() <= 2) {
        const std::optional<ProbeResult> r = probe(event->position());
        Q_EMIT probed(r.has_value(), r.value_or(ProbeResult{}));
    }
}

std::optional<ProbeResult> Viewport::probe(QPointF pixel) const {
    if (m_levels.empty() || !m_table || width() <= 0 || height() <= 0) return std::nullopt;
    return probePoint(*m_levels.front(), m_field, m_camera, width(), height(), {pixel.x(), pixel.y()}, 24.0, m_tf,
                      m_settings.clipBox);
}

bool Viewport::event(QEvent* event) {
    if (event->type() == QEvent::NativeGesture) {
        auto* gesture = static_cast<QNativeGestureEvent*>(event);
        if (gesture->gestureType() == Qt::ZoomNativeGesture) {
            // value(): the change of scale since the last event (positive: fingers apart, zoom in).
            if (m_camera.projection == Projection::Perspective) {
                beginInteraction();
                m_wheelIdle->start();
            }
            zoomBy(std::exp(-gesture->value()));
            event->accept();
            return true;
        }
        if (gesture->gestureType() == Qt::EndNativeGesture) {
            m_wheelIdle->start();
            event->accept();
            return true;
        }
    } else if (event->type() == QEvent::Gesture) {
        auto* gestures = static_cast<QGestureEvent*>(event);
        if (auto* pinch = static_cast<QPinchGesture*>(gestures->gesture(Qt::PinchGesture))) {
            if (pinch->changeFlags() & QPinchGesture::ScaleFactorChanged) {
                if (m_camera.projection == Projection::Perspective) beginInteraction();
                const double scale = pinch->scaleFactor(); // since the last event
                if (scale > 0.0) zoomBy(1.0 / scale);
            }
            if (pinch->state() == Qt::GestureFinished || pinch->state() == Qt::GestureCanceled) endInteraction();
            gestures->accept(pinch);
            return true;
        }
    }
    return QOpenGLWidget::event(event);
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

bool Viewport::isViewKey(const QKeyEvent& event) {
    // Bare letters (Shift for the minus axes): with Ctrl, Alt or Meta they are shortcuts of the window
    // (Ctrl+Shift+Z is Redo, not a view along -Z).
    const Qt::KeyboardModifiers mods = event.modifiers() & ~(Qt::KeypadModifier | Qt::ShiftModifier);
    if (mods != Qt::NoModifier) return false;
    switch (event.key()) {
    case Qt::Key_R:
    case Qt::Key_X:
    case Qt::Key_Y:
    case Qt::Key_Z:
    case Qt::Key_I:
    case Qt::Key_O: return true;
    default: return false;
    }
}

void Viewport::keyPressEvent(QKeyEvent* event) {
    if (!isViewKey(*event)) {
        QOpenGLWidget::keyPressEvent(event);
        return;
    }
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
