// SPDX-License-Identifier: BSD-3-Clause
// The viewport meshes off the GUI thread (GL: xcb under Xvfb; skipped without a display or OpenGL 3.3):
// the event loop keeps turning while a 300K-point level meshes, a burst of camera changes ends with
// exactly the last camera drawn, Auto refines from the coarsest level to the finest, a colour-only
// transfer-function edit needs no worker frame while an opacity edit re-delivers the cached meshes, and
// destroying the viewport mid-frame leaves no thread behind.
//
// No outcome here depends on how fast the machine is or on which thread runs first: where a test needs a
// frame to be in flight while it acts, a FrameGate holds the worker at the start of the frame
// (Viewport::setFrameStartHookForTesting) until the test has acted; every wait is for an event (a signal,
// !framePending()), with a timeout that only ends a hung run.
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "viewport.h"
#include "pipeline/frame_pipeline.h"
#include "render/frame_export.h"
#include "render/cpu_compositor.h"

#include <QDir>
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QNativeGestureEvent>
#include <QPointingDevice>
#include <QSignalSpy>
#include <QTimer>
#include <QtTest/QtTest>

#include <cmath>

#include <algorithm>
#include <condition_variable>
#include <memory>
#include <mutex>

using namespace slabcast;

namespace {
std::shared_ptr<const Volume> demo(std::size_t points) {
    DemoOptions options;
    options.scene = DemoScene::Halos;
    options.points = points;
    options.seed = 3;
    return std::make_shared<const Volume>(generateDemoScene(options));
}

TransferFunction rampFor(const Volume& volume, double maxOpacity) {
    const auto& values = volume.fields.front().values;
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    return TransferFunction::ramp(double(*lo), double(*hi), maxOpacity);
}

bool sameCamera(const Camera& a, const Camera& b) {
    return a.eye == b.eye && a.centre == b.centre && a.up == b.up && a.projection == b.projection &&
           a.viewAngle == b.viewAngle && a.parallelScale == b.parallelScale;
}

/// Threads of this process (Linux: /proc/self/task).
int threadCount() { return int(QDir("/proc/self/task").entryList(QDir::Dirs | QDir::NoDotAndDotDot).size()); }

/// Where a wait ends only a hung run: generous for a 300K-point frame under a sanitizer on a busy machine.
constexpr int kPatienceMs = 120000;

/// Shows `vp` and waits for its first paint; false when there is no OpenGL 3.3 to draw with.
bool showAndInitialize(Viewport& vp) {
    vp.resize(320, 240);
    vp.show();
    if (!QTest::qWaitForWindowExposed(&vp, kPatienceMs)) return false;
    if (!QTest::qWaitFor([&vp] { return vp.isValid(); }, kPatienceMs)) return false; // initializeGL has run
    return !vp.renderer().isEmpty();
}

/// Holds the viewport's worker at the start of each frame while closed (the frame counts as in flight, it has
/// not meshed yet), so that a test can act while a frame is in flight, deterministically. Open by default.
/// Declare it after the Viewport: it opens when destroyed, before the viewport joins its worker.
class FrameGate {
  public:
    explicit FrameGate(Viewport& vp) : m_state(std::make_shared<State>()) {
        vp.setFrameStartHookForTesting([state = m_state](int level) { state->pass(level); });
    }
    ~FrameGate() { open(); }
    FrameGate(const FrameGate&) = delete;
    FrameGate& operator=(const FrameGate&) = delete;

    void close() {
        std::lock_guard lock(m_state->mutex);
        m_state->open = false;
    }
    void open() {
        {
            std::lock_guard lock(m_state->mutex);
            m_state->open = true;
        }
        m_state->opened.notify_all();
    }
    /// Lets one frame through (the one held now, or the next to arrive) and holds the ones after it.
    void letOnePass() {
        {
            std::lock_guard lock(m_state->mutex);
            m_state->passes = 1;
        }
        m_state->opened.notify_all();
    }
    /// Frames that have reached the gate so far (held or passed).
    int arrivals() const {
        std::lock_guard lock(m_state->mutex);
        return m_state->arrivals;
    }
    /// True while a frame waits at the closed gate.
    bool holding() const {
        std::lock_guard lock(m_state->mutex);
        return m_state->holding;
    }
    /// The level of the frame that reached the gate last (-1 before any).
    int lastLevel() const {
        std::lock_guard lock(m_state->mutex);
        return m_state->lastLevel;
    }

  private:
    struct State {
        std::mutex mutex;
        std::condition_variable opened;
        bool open = true;
        int passes = 0; ///< frames let through while closed
        bool holding = false;
        int arrivals = 0;
        int lastLevel = -1;
        void pass(int level) {
            std::unique_lock lock(mutex);
            ++arrivals;
            lastLevel = level;
            holding = !open && passes == 0;
            opened.wait(lock, [this] { return open || passes > 0; });
            if (!open) --passes;
            holding = false;
        }
    };
    std::shared_ptr<State> m_state; // shared with the hook, which may outlive this object by a frame
};
} // namespace

class ViewportTest : public QObject {
    Q_OBJECT
  private:
    std::shared_ptr<const Volume> m_fine;   // 300,000 points
    std::shared_ptr<const Volume> m_coarse; // 20,000 points, same fields

    static void sendMouse(Viewport& vp, QEvent::Type type, QPoint p, Qt::MouseButton button, Qt::MouseButtons buttons) {
        QMouseEvent event(type, QPointF(p), QPointF(vp.mapToGlobal(p)), button, buttons, Qt::NoModifier);
        QCoreApplication::sendEvent(&vp, &event);
    }

    /// A left drag of `moves` moves of `step` pixels, each waiting for its frame to be drawn before the next
    /// (a slow drag, at any speed of the machine); returns the frames drawn before the release, -1 when a
    /// move's frame did not come.
    static qsizetype stepDrag(Viewport& vp, int moves, QPoint step = QPoint(2, 1)) {
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QPoint p(100, 100);
        sendMouse(vp, QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
        bool ok = true;
        for (int i = 0; i < moves && ok; ++i) {
            p += step;
            const qsizetype before = frames.size();
            sendMouse(vp, QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton);
            ok = QTest::qWaitFor([&] { return frames.size() > before; }, kPatienceMs);
        }
        const qsizetype during = frames.size();
        sendMouse(vp, QEvent::MouseButtonRelease, p, Qt::LeftButton, Qt::NoButton);
        return ok ? during : -1;
    }

    /// Shows the coarse volume at level 0 with a faint ramp and waits for its frame; false when it never came.
    bool drawCoarseLevel(Viewport& vp) const {
        vp.setTransferFunction(rampFor(*m_coarse, 0.05));
        vp.setLevelChoice(false, 0, 0.033);
        QSignalSpy idle(&vp, &Viewport::idle);
        vp.setLevels({m_coarse}, true);
        return idle.wait(kPatienceMs);
    }

  private Q_SLOTS:
    void initTestCase() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("no X display (run under xvfb-run with QT_QPA_PLATFORM=xcb)");
        m_fine = demo(300'000);
        m_coarse = demo(20'000);
    }

    void eventLoopRunsWhileALevelMeshes() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        FrameGate gate(vp);
        gate.close();
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(false, 0, 0.033);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        int ticksInFlight = 0;
        QTimer ticker;
        ticker.setInterval(10);
        connect(&ticker, &QTimer::timeout, this, [&] {
            if (frames.isEmpty() && vp.framePending()) ++ticksInFlight;
        });
        ticker.start();
        vp.setLevels({m_fine}, true);
        QVERIFY(vp.framePending());
        // The worker holds the 300K frame: a GUI thread that waited for the worker would not turn its event
        // loop now (and the ticks would never come).
        QTRY_VERIFY_WITH_TIMEOUT(gate.holding(), kPatienceMs);
        QTRY_VERIFY_WITH_TIMEOUT(ticksInFlight >= 3, kPatienceMs);
        QVERIFY(frames.isEmpty());
        const int ticksHeld = ticksInFlight;
        gate.open();
        QVERIFY(frames.wait(kPatienceMs));
        ticker.stop();
        const auto stats = frames.first().at(1).value<FrameStats>();
        qInfo("300K-point frame: %.0f ms of meshing, %d ticks of a 10 ms timer while it meshed (printed, not "
              "asserted: it depends on the machine's speed)",
              stats.totalSeconds * 1000.0, ticksInFlight - ticksHeld);
        QVERIFY(stats.complete);
        QVERIFY(stats.points > 0);
        QVERIFY(stats.triangles > 0);
        QCOMPARE(frames.first().at(0).toInt(), 0);
        QVERIFY(vp.lastDrawnCamera().has_value());
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));
    }

    // Camera changes in bursts with pauses between them: whichever frames finish in the pauses are drawn
    // (that depends on the machine), the last camera is always the one drawn last, complete. That only the
    // last of a burst is meshed is thousandRapidViewChangesDrawOnlyTheLast.
    void burstOfCameraChangesDrawsTheLast() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(false, 0, 0.033);
        vp.setLevels({m_fine}, true);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QVERIFY(frames.wait(kPatienceMs));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), kPatienceMs);
        frames.clear();
        const Camera first = vp.camera();
        for (int i = 0; i < 50; ++i) {
            vp.rotateBy(7.0, 3.0); // perspective: every one needs new meshes
            QCoreApplication::processEvents(); // submits it, stopping the one in flight
            if (i % 10 == 9) QTest::qWait(3);
        }
        QVERIFY(!sameCamera(first, vp.camera()));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), kPatienceMs);
        QVERIFY(!frames.isEmpty());
        QVERIFY(frames.size() <= 50);
        QVERIFY(vp.lastDrawnCamera().has_value());
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));
        QVERIFY(frames.last().at(1).value<FrameStats>().complete);
    }

    // Issue 10, faults survived: 1,000 view changes while the 300K-point level's frame is in flight (held at
    // the worker's gate: at any speed of the machine), one per event-loop turn (each submits its frame and
    // stops the one in flight). Not one stale frame may be drawn, only the last view, once; a frame is in
    // flight throughout; no thread is left behind.
    void thousandRapidViewChangesDrawOnlyTheLast() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        FrameGate gate(vp);
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(false, 0, 0.033);
        vp.setLevels({m_fine}, true);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QVERIFY(frames.wait(kPatienceMs));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), kPatienceMs);
        const int threadsBefore = threadCount();
        frames.clear();
        // The camera of every frame drawn from here on, and whether it was the view current at the time.
        std::vector<Camera> drawn;
        int staleDrawn = 0;
        const auto connection = connect(&vp, &Viewport::frameRendered, this, [&] {
            QVERIFY(vp.lastDrawnCamera().has_value());
            drawn.push_back(*vp.lastDrawnCamera());
            if (!sameCamera(drawn.back(), vp.camera())) ++staleDrawn;
        });
        const Camera first = vp.camera();
        gate.close();
        const int arrivalsBefore = gate.arrivals();
        int notInFlight = 0;
        QElapsedTimer burst;
        burst.start();
        for (int i = 0; i < 1000; ++i) {
            vp.rotateBy(i % 2 ? 5.0 : -3.0, i % 3 ? 2.0 : -1.0); // perspective: every view needs new meshes
            QCoreApplication::processEvents(); // submits it, stopping the one in flight
            if (!vp.framePending()) ++notInFlight;
        }
        const Camera last = vp.camera();
        qInfo("1,000 view changes in %lld ms, all while a frame was queued or held", burst.elapsed());
        QVERIFY(!sameCamera(first, last));
        QCOMPARE(notInFlight, 0);
        QVERIFY(frames.isEmpty());
        gate.open();
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), kPatienceMs);
        disconnect(connection);
        QCOMPARE(staleDrawn, 0);
        QCOMPARE(frames.size(), qsizetype(1)); // 999 stale frames cancelled, none drawn
        QCOMPARE(int(drawn.size()), 1);
        QVERIFY(sameCamera(drawn.back(), last));
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), last));
        // At most two frames started: the one held at the gate (stopped before it meshed) and the last.
        QVERIFY(gate.arrivals() - arrivalsBefore <= 2);
        const auto stats = frames.last().at(1).value<FrameStats>();
        QVERIFY(stats.complete);
        QVERIFY(!stats.reusedMeshes);
        QCOMPARE(frames.last().at(0).toInt(), 0);
        QCOMPARE(threadCount(), threadsBefore);
    }

    void autoRefinesFromCoarsestToFinest() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        FrameGate gate(vp);
        gate.close();
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(true, 0, 0.033);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QSignalSpy idle(&vp, &Viewport::idle);
        vp.setLevels({m_fine, m_coarse}, true);
        // The coarse frame passes; the refinement it requests waits at the gate until the coarse one is drawn
        // (were the fine frame faster than the coarse one's paint, the coarse one would be replaced unseen).
        QTRY_VERIFY_WITH_TIMEOUT(gate.holding(), kPatienceMs);
        QCOMPARE(gate.lastLevel(), 1);
        gate.letOnePass();
        QTRY_VERIFY_WITH_TIMEOUT(frames.size() == 1, kPatienceMs);
        QCOMPARE(frames.first().at(0).toInt(), 1); // the coarse level first
        QVERIFY(idle.isEmpty());
        QTRY_VERIFY_WITH_TIMEOUT(gate.holding(), kPatienceMs);
        QCOMPARE(gate.lastLevel(), 0);
        gate.open();
        QVERIFY(idle.wait(kPatienceMs));
        QCOMPARE(vp.lastLevel(), 0); // idle only once refined to the finest
        QVERIFY(!vp.framePending());
        QCOMPARE(idle.size(), 1);
        QCOMPARE(frames.size(), qsizetype(2));
        QCOMPARE(frames.last().at(0).toInt(), 0); // then the finest
        const std::vector<double> times = vp.levelTimes();
        QCOMPARE(times.size(), std::size_t(2));
        QVERIFY(std::isfinite(times[0]) && times[0] > 0.0);
        QVERIFY(std::isfinite(times[1]) && times[1] > 0.0);
    }

    void autoRespectsTheRefinementCap() {
        Viewport vp;
        QVERIFY_THROWS_EXCEPTION(RangeError, vp.setLevelChoice(true, 0, 0.033, -1)); // degenerate: negative
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(true, 0, 0.033, 1); // refine no further than level 1
        QCOMPARE(vp.refineCap(), 1);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QSignalSpy idle(&vp, &Viewport::idle);
        vp.setLevels({m_fine, m_coarse}, true);
        QVERIFY(idle.wait(kPatienceMs));
        QCOMPARE(vp.lastLevel(), 1);
        for (const QList<QVariant>& f : frames) QCOMPARE(f.at(0).toInt(), 1); // never the finest
        // The old overload keeps the cap.
        vp.setLevelChoice(true, 0, 0.05);
        QCOMPARE(vp.refineCap(), 1);
        QVERIFY(idle.wait(kPatienceMs));
        QCOMPARE(vp.lastLevel(), 1);
        // Lifting the cap refines to the finest.
        idle.clear();
        vp.setLevelChoice(true, 0, 0.033, 0);
        QTRY_VERIFY_WITH_TIMEOUT(!idle.isEmpty() && vp.lastLevel() == 0, kPatienceMs);
        // A cap beyond the coarsest level draws the coarsest.
        idle.clear();
        vp.setLevelChoice(true, 0, 0.033, 7);
        QTRY_VERIFY_WITH_TIMEOUT(!idle.isEmpty() && vp.lastLevel() == 1, kPatienceMs);
    }

    void pinchZoomsTheCamera() {
        Viewport vp;
        vp.setLevels({m_coarse}, true);
        const auto pinch = [&vp](Qt::NativeGestureType type, double value) {
            const QPointF p(50, 50);
            QNativeGestureEvent event(type, QPointingDevice::primaryPointingDevice(), 2, p, p,
                                      QPointF(vp.mapToGlobal(p.toPoint())), value, QPointF());
            QCoreApplication::sendEvent(&vp, &event);
            return event.isAccepted();
        };
        const auto distance = [&vp] { return glm::length(vp.camera().eye - vp.camera().centre); };
        const double before = distance();
        QVERIFY(before > 0.0);
        pinch(Qt::BeginNativeGesture, 0.0);
        QVERIFY(pinch(Qt::ZoomNativeGesture, 0.5)); // fingers apart: closer
        QVERIFY(std::abs(distance() - before * std::exp(-0.5)) < 1e-9 * before);
        QVERIFY(pinch(Qt::ZoomNativeGesture, -0.5)); // and back
        QVERIFY(std::abs(distance() - before) < 1e-9 * before);
        pinch(Qt::EndNativeGesture, 0.0);
        vp.toggleProjection(); // orthographic: the parallel scale
        const double scale = vp.camera().parallelScale;
        QVERIFY(pinch(Qt::ZoomNativeGesture, 0.25));
        QVERIFY(std::abs(vp.camera().parallelScale - scale * std::exp(-0.25)) < 1e-9 * scale);
        const double eye = distance();
        QVERIFY(pinch(Qt::ZoomNativeGesture, 0.0)); // degenerate: no change of scale
        QVERIFY(std::abs(vp.camera().parallelScale - scale * std::exp(-0.25)) < 1e-9 * scale);
        QCOMPARE(distance(), eye);
    }

    // Issue 19, missing 10: a click reads the data under the cursor (a drag does not).
    void clickReadsTheValueUnderTheCursor() {
        Viewport vp;
        vp.resize(300, 200);
        vp.setTransferFunction(rampFor(*m_coarse, 0.05));
        vp.setLevels({m_coarse}, true);
        QSignalSpy probed(&vp, &Viewport::probed);
        const QPoint centre(150, 100);
        sendMouse(vp, QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton);
        sendMouse(vp, QEvent::MouseButtonRelease, centre, Qt::LeftButton, Qt::NoButton);
        QCOMPARE(probed.size(), 1);
        QVERIFY(probed.first().at(0).toBool()); // the data fills the middle of the default view
        const ProbeResult r = probed.first().at(1).value<ProbeResult>();
        const std::optional<ProbeResult> direct = vp.probe(QPointF(centre));
        QVERIFY(direct);
        QCOMPARE(r.point, direct->point);
        QCOMPARE(r.value, double(m_coarse->fields[0].values[r.point]));
        QVERIFY(r.pixelDistance <= 24.0);
        // A drag rotates and reads nothing; a click on the empty corner reads that nothing is there.
        sendMouse(vp, QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton);
        sendMouse(vp, QEvent::MouseMove, centre + QPoint(20, 0), Qt::NoButton, Qt::LeftButton);
        sendMouse(vp, QEvent::MouseButtonRelease, centre + QPoint(20, 0), Qt::LeftButton, Qt::NoButton);
        QCOMPARE(probed.size(), 1);
        vp.resetCamera();
        sendMouse(vp, QEvent::MouseButtonPress, QPoint(1, 1), Qt::LeftButton, Qt::LeftButton);
        sendMouse(vp, QEvent::MouseButtonRelease, QPoint(1, 1), Qt::LeftButton, Qt::NoButton);
        QCOMPARE(probed.size(), 2);
        QVERIFY(!probed.last().at(0).toBool());
    }

    // Issue 19, missing 9: a right drag zooms as in ParaView (up: closer), and back down to where it was.
    void rightDragZooms() {
        Viewport vp;
        vp.setLevels({m_coarse}, true);
        const auto distance = [&vp] { return glm::length(vp.camera().eye - vp.camera().centre); };
        const double before = distance();
        const glm::dvec3 direction = vp.camera().viewDirection();
        sendMouse(vp, QEvent::MouseButtonPress, QPoint(100, 200), Qt::RightButton, Qt::RightButton);
        sendMouse(vp, QEvent::MouseMove, QPoint(100, 150), Qt::NoButton, Qt::RightButton);
        const double closer = distance();
        QVERIFY(std::abs(closer - before * std::pow(1.01, -50.0)) < 1e-9 * before);
        sendMouse(vp, QEvent::MouseMove, QPoint(100, 200), Qt::NoButton, Qt::RightButton);
        sendMouse(vp, QEvent::MouseButtonRelease, QPoint(100, 200), Qt::RightButton, Qt::NoButton);
        QVERIFY(std::abs(distance() - before) < 1e-9 * before);
        QVERIFY(glm::length(vp.camera().viewDirection() - direction) < 1e-12); // a zoom, not a turn
    }

    // Issue 19, bug 9: the view keys are bare letters (Shift: the minus axis); with Ctrl, Alt or Meta they are
    // the window's shortcuts (Ctrl+Z undo, Ctrl+Shift+Z redo) and leave the camera alone.
    void viewKeysIgnoreShortcutModifiers() {
        Viewport vp;
        vp.setLevels({m_coarse}, true);
        const auto press = [&vp](int key, Qt::KeyboardModifiers modifiers) {
            QKeyEvent event(QEvent::KeyPress, key, modifiers);
            QCoreApplication::sendEvent(&vp, &event);
            return event.isAccepted();
        };
        const auto direction = [&vp] { return glm::normalize(vp.camera().centre - vp.camera().eye); };
        vp.viewIsometric();
        const Camera iso = vp.camera();
        for (Qt::KeyboardModifiers m : {Qt::KeyboardModifiers(Qt::ControlModifier),
                                        Qt::KeyboardModifiers(Qt::ControlModifier | Qt::ShiftModifier),
                                        Qt::KeyboardModifiers(Qt::AltModifier), Qt::KeyboardModifiers(Qt::MetaModifier)}) {
            for (int key : {Qt::Key_Z, Qt::Key_X, Qt::Key_Y, Qt::Key_I, Qt::Key_R, Qt::Key_O}) {
                QVERIFY(!press(key, m));
                QCOMPARE(vp.camera().eye, iso.eye);
                QCOMPARE(vp.camera().projection, iso.projection);
            }
        }
        vp.viewAlong(ViewAxis::MinusZ);
        const glm::dvec3 minusZ = direction();
        vp.viewAlong(ViewAxis::PlusZ);
        const glm::dvec3 plusZ = direction();
        QVERIFY(glm::length(minusZ - plusZ) > 1.0);
        vp.viewIsometric();
        QVERIFY(press(Qt::Key_Z, Qt::ShiftModifier));
        QVERIFY(glm::length(direction() - minusZ) < 1e-9);
        QVERIFY(press(Qt::Key_Z, Qt::NoModifier));
        QVERIFY(glm::length(direction() - plusZ) < 1e-9);
        QVERIFY(press(Qt::Key_X, Qt::KeypadModifier)); // a keypad key is still the letter
    }

    void boundingBoxWireframeToggles() {
        Viewport vp;
        QVERIFY(vp.showBoundingBox()); // default on
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        QVERIFY(drawCoarseLevel(vp));
        vp.viewIsometric(); // the box's edges are not hidden behind one another
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), kPatienceMs);
        const QImage with = vp.grabFramebuffer();
        vp.setShowBoundingBox(false);
        QVERIFY(!vp.showBoundingBox());
        // The buffered frame is composited again (in chunks; slow under a sanitizer on a busy machine).
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), kPatienceMs);
        const QImage without = vp.grabFramebuffer();
        QCOMPARE(with.size(), without.size());
        int different = 0;
        for (int y = 0; y < with.height(); ++y)
            for (int x = 0; x < with.width(); ++x)
                if (with.pixel(x, y) != without.pixel(x, y)) ++different;
        QVERIFY2(different > 50, qPrintable(QString("%1 pixels differ").arg(different)));
        vp.setShowBoundingBox(true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), kPatienceMs);
        const QImage again = vp.grabFramebuffer();
        QVERIFY(again == with); // the same frame, with the box again
    }

    // Issue 19, missing 1: the colour legend, beside the data, with the field's name and the ticks of the range.
    void colorLegendShowsBesideTheData() {
        Viewport vp;
        QVERIFY(vp.showColorLegend()); // default on
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        QVERIFY(drawCoarseLevel(vp));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), kPatienceMs);
        const QImage with = vp.grabFramebuffer();
        const QRect legend = vp.colorLegendRect();
        QVERIFY2(!legend.isEmpty(), "no legend drawn");
        QVERIFY(QRect(QPoint(0, 0), vp.size()).contains(legend));
        QVERIFY(!vp.colorLegend().ticks().ticks.empty());
        vp.setShowColorLegend(false);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), kPatienceMs);
        const QImage without = vp.grabFramebuffer();
        QVERIFY(vp.colorLegendRect().isEmpty());
        // Only the legend's pixels change, and the bar's colours are there.
        const double ratio = with.devicePixelRatio();
        const QRect device(QPointF(legend.topLeft()) .toPoint() * ratio, legend.size() * ratio);
        int inside = 0, outside = 0;
        for (int y = 0; y < with.height(); ++y)
            for (int x = 0; x < with.width(); ++x)
                if (with.pixel(x, y) != without.pixel(x, y)) ++(device.contains(x, y) ? inside : outside);
        QVERIFY2(inside > 200 && outside == 0, qPrintable(QString("%1 inside, %2 outside").arg(inside).arg(outside)));
        // The default view frames the data in the middle: the legend sits beside it, not over it.
        vp.setShowColorLegend(true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), kPatienceMs);
        (void)vp.grabFramebuffer();
        const QRectF data = vp.projectedDataRect();
        const QRect placed = vp.colorLegendRect();
        if (data.left() > placed.width() + 4 || vp.width() - data.right() > placed.width() + 4)
            QVERIFY2(!QRectF(placed).intersects(data), "the legend covers the data although there is room");
    }

    void dragShowsCoarseFramesThenRefines() {
        // A budget no level meets: Auto navigates on the coarsest level (at any speed of the machine), then
        // refines to the finest once the user lets go.
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(true, 0, 1e-6);
        vp.setLevels({m_fine, m_coarse}, true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && vp.lastLevel() == 0, kPatienceMs);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        const qsizetype duringDrag = stepDrag(vp, 5);
        QCOMPARE(duringDrag, qsizetype(5));
        for (qsizetype i = 0; i < duringDrag; ++i) QCOMPARE(frames.at(i).at(0).toInt(), 1);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && vp.lastLevel() == 0, kPatienceMs);
        QCOMPARE(frames.last().at(0).toInt(), 0);
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));
    }

    void dragDrawsCoherentFramesAndStopsOnAReslicedOne() {
        // Issue 9, temporal coherence: while the user drags in small steps the pipeline keeps the slabs and
        // re-meshes them (FrameStats::coherent); the frame the user stops on is a normal re-sliced one.
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_coarse, 0.5));
        vp.setLevelChoice(true, 0, 0.033);
        vp.setLevels({m_coarse}, true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing() && vp.lastLevel() == 0, kPatienceMs);
        std::vector<FrameStats> stats;
        connect(&vp, &Viewport::frameRendered, this,
                [&](int, const FrameStats& s, double) { stats.push_back(s); });
        // One pixel per move (3/4 of a degree here: the viewport's height is half a turn), each move waiting
        // for its frame: a slow drag.
        const qsizetype during = stepDrag(vp, 12, QPoint(1, 0));
        QCOMPARE(during, qsizetype(12));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), kPatienceMs);
        const auto coherent = std::count_if(stats.begin(), stats.begin() + std::ptrdiff_t(during),
                                            [](const FrameStats& s) { return s.coherent; });
        qInfo("%lld of %lld drag frames coherent", qint64(coherent), qint64(during));
        QVERIFY(coherent >= 4);
        QVERIFY(stats.size() > std::size_t(during));
        QVERIFY(!stats.back().coherent);
        QVERIFY(!stats.back().reusedMeshes); // re-sliced, not the last drag frame's meshes again
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));
    }

    void navigationLowersTheResolutionOnlyWhileMoving() {
        // A budget no composite meets: navigation frames drop to the smallest resolution; the frame after the
        // release is at full resolution again; with the option off, every frame is.
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        QVERIFY(vp.reducedResolutionWhileNavigating()); // the default
        vp.setTransferFunction(rampFor(*m_coarse, 0.5));
        vp.setLevelChoice(true, 0, 1e-6);
        vp.setLevels({m_coarse}, true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing() && vp.lastLevel() == 0, kPatienceMs);
        QCOMPARE(vp.lastDivisor(), 1); // not a navigation frame
        std::vector<int> divisors;
        connect(&vp, &Viewport::frameRendered, this, [&] { divisors.push_back(vp.lastDivisor()); });
        const qsizetype during = stepDrag(vp, 4);
        QCOMPARE(during, qsizetype(4));
        for (qsizetype i = 0; i < during; ++i) QCOMPARE(divisors[std::size_t(i)], Viewport::kMaxNavigationDivisor);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), kPatienceMs);
        QCOMPARE(vp.lastDivisor(), 1);
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));

        vp.setReducedResolutionWhileNavigating(false);
        divisors.clear();
        QCOMPARE(stepDrag(vp, 3), qsizetype(3));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), kPatienceMs);
        for (int d : divisors) QCOMPARE(d, 1);
    }

    void slowNavigationFramesAreNotStarvedByMoves() {
        // Each navigation frame meshes for longer than the time between two moves. Were each move to stop the
        // frame in flight, none would be drawn until the release; a navigation frame younger than twice the
        // budget runs to its end instead, the next view waiting behind it. The first frame of the drag is held
        // at the gate while 20 more moves come, then let through alone: it must be drawn while the next one is
        // still held. (The budget of 30 s makes its patience a minute: far more than the test takes.)
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        FrameGate gate(vp);
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(true, 0, 30.0);
        vp.setLevels({m_fine}, true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && vp.lastLevel() == 0, kPatienceMs);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        gate.close();
        const int arrivals = gate.arrivals();
        QPoint p(100, 100);
        sendMouse(vp, QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
        p += QPoint(2, 1);
        sendMouse(vp, QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton);
        QTRY_VERIFY_WITH_TIMEOUT(gate.holding(), kPatienceMs);
        const Camera firstView = vp.camera();
        for (int i = 0; i < 20; ++i) {
            p += QPoint(2, 1);
            sendMouse(vp, QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton);
            QCoreApplication::processEvents(); // submits the move's frame behind the held one
        }
        gate.letOnePass();
        // The held frame ends (the next one reaches the gate), and is drawn, while the user still drags.
        QTRY_VERIFY_WITH_TIMEOUT(gate.arrivals() == arrivals + 2 && gate.holding(), kPatienceMs);
        QTRY_VERIFY_WITH_TIMEOUT(!frames.isEmpty(), kPatienceMs);
        QCOMPARE(frames.size(), qsizetype(1));
        QVERIFY(frames.first().at(1).value<FrameStats>().complete);
        QVERIFY(!frames.first().at(1).value<FrameStats>().reusedMeshes);
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), firstView));
        gate.open();
        sendMouse(vp, QEvent::MouseButtonRelease, p, Qt::LeftButton, Qt::NoButton);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), kPatienceMs);
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));
    }

    void colourEditRecompositesOpacityEditReCulls() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        TransferFunction tf = rampFor(*m_coarse, 0.5);
        vp.setTransferFunction(tf);
        vp.setLevelChoice(false, 0, 0.033);
        vp.setLevels({m_coarse}, true);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QVERIFY(frames.wait(kPatienceMs));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), kPatienceMs);
        frames.clear();

        tf.colors.front().rgb = glm::dvec3(1.0, 0.0, 0.0); // same opacity: same culling, no worker frame
        vp.setTransferFunction(tf);
        QVERIFY(!vp.framePending());
        QVERIFY(vp.compositing()); // the buffered frame, composited again with the new colours
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), kPatienceMs);
        QVERIFY(!vp.framePending());
        QVERIFY(frames.isEmpty());

        tf.opacities.back().opacity = 0.9; // culling changes: the cached meshes are re-delivered
        vp.setTransferFunction(tf);
        QVERIFY(vp.framePending());
        QVERIFY(frames.wait(kPatienceMs));
        QVERIFY(frames.first().at(1).value<FrameStats>().reusedMeshes);
    }

    // A 300K-point frame is composited over several paints (each ~15 ms of slabs, then update()), the event
    // loop turning between them, and the final image equals a one-go composite of the same frame. The chunk
    // is one slab here, so that the count of paints does not depend on the speed of the GL.
    void largeFrameCompositesOverSeveralPaints() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setCompositeChunkSecondsForTesting(0.0);
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(false, 0, 0.033);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        vp.setLevels({m_fine}, true);
        // Count event-loop turns while the composite is open: a zero timer fires once per turn.
        int turnsWhileCompositing = 0;
        QTimer turns;
        turns.setInterval(0);
        QObject::connect(&turns, &QTimer::timeout, [&] {
            if (vp.compositing() && vp.compositePaints() > 0) ++turnsWhileCompositing;
        });
        turns.start();
        QVERIFY(frames.wait(kPatienceMs));
        turns.stop();
        const int paints = vp.compositePaints();
        const auto slabs = frames.first().at(1).value<FrameStats>().deliveredSlabs;
        qInfo("300K composite of %zu slabs: %d paints, %d event-loop turns in between", std::size_t(slabs), paints,
              turnsWhileCompositing);
        QVERIFY(slabs >= 2);
        QCOMPARE(std::size_t(paints), std::size_t(slabs)); // one slab per paint
        QVERIFY(turnsWhileCompositing >= paints - 1);
        QVERIFY(!vp.compositing());
        const QImage chunked = vp.grabFramebuffer();
        // A second composite of the same buffered frame (restarted, chunked anew) gives the same image; that a
        // resumed composite equals a one-pass one is GlCompositorTest.ResumedFrameEqualsOnePassAndTextureStaysComplete.
        vp.setTransferFunction(rampFor(*m_fine, 0.5)); // same table values: composited anew, no worker frame
        QVERIFY(vp.compositing());
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), kPatienceMs);
        const QImage again = vp.grabFramebuffer();
        QCOMPARE(again, chunked);
        QVERIFY(!chunked.isNull());
    }

    void opacityEditDoesNotStopTheFrameInFlight() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        FrameGate gate(vp);
        gate.close();
        TransferFunction tf = rampFor(*m_fine, 0.5);
        vp.setTransferFunction(tf);
        vp.setLevelChoice(false, 0, 0.033);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        vp.setLevels({m_fine}, true);
        QTRY_VERIFY_WITH_TIMEOUT(gate.holding(), kPatienceMs); // the 300K frame is in flight
        tf.opacities.back().opacity = 0.8;
        vp.setTransferFunction(tf);
        QCoreApplication::processEvents(); // submits the re-cull frame behind it
        QVERIFY(frames.isEmpty());
        gate.open();
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), kPatienceMs);
        // The first frame finished its meshing (had it been stopped, the second would have meshed anew);
        // the second re-culled its meshes. (The first may never be shown: the second can arrive before the
        // next paint.)
        QCOMPARE(gate.arrivals(), 2);
        QVERIFY(!frames.isEmpty());
        QVERIFY(frames.last().at(1).value<FrameStats>().reusedMeshes);
        QVERIFY(std::isfinite(vp.levelTimes().at(0)));
    }

    void destroyingMidFrameLeavesNoThread() {
        {
            // Warm-up: whatever the platform and the GL driver start once per process is started now.
            Viewport warm;
            if (!showAndInitialize(warm)) QSKIP("no OpenGL 3.3");
        }
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
        const int before = threadCount();
        auto* vp = new Viewport;
        if (!showAndInitialize(*vp)) {
            delete vp;
            QSKIP("no OpenGL 3.3");
        }
        auto gate = std::make_unique<FrameGate>(*vp);
        gate->close();
        QSignalSpy frames(vp, &Viewport::frameRendered);
        vp->setTransferFunction(rampFor(*m_fine, 0.5));
        vp->setLevelChoice(false, 0, 0.033);
        vp->setLevels({m_fine}, true);
        QTRY_VERIFY_WITH_TIMEOUT(gate->holding(), kPatienceMs); // the worker has the frame
        QVERIFY(vp->framePending());
        QVERIFY(frames.isEmpty());
        gate.reset(); // opens: the worker meshes now, and nothing can draw it before the delete below
        QElapsedTimer clock;
        clock.start();
        delete vp;
        qInfo("destroyed mid-frame in %lld ms", qint64(clock.elapsed()));
        QTRY_VERIFY_WITH_TIMEOUT(threadCount() <= before, kPatienceMs);
    }

    // The viewport's picture is slabcast-cli render's picture of the same state: the same pipeline and
    // transfer function through the CPU compositor (what render uses without a display), flattened over the
    // background, its values as they are (no sRGB encode: as ParaView shows them, issue 17), against the
    // viewport's framebuffer.
    void screenshotMatchesTheRenderOfTheSameState() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        const TransferFunction tf = rampFor(*m_coarse, 0.8);
        vp.setTransferFunction(tf);
        vp.setLevelChoice(false, 0, 0.033);
        const glm::dvec3 background(0.1, 0.1, 0.12);
        vp.setBackground(background);
        vp.setShowColorLegend(false); // the picture alone (colorLegendShowsBesideTheData checks the legend)
        QSignalSpy idle(&vp, &Viewport::idle);
        vp.setLevels({m_coarse}, true);
        QVERIFY(idle.wait(kPatienceMs));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), kPatienceMs);
        const QImage shot = vp.grabFramebuffer().convertToFormat(QImage::Format_RGB888);

        FramePipeline pipeline;
        pipeline.setVolume(m_coarse);
        pipeline.setTransferTable(std::make_shared<const TransferTable>(tf));
        CompositorSettings cs;
        cs.width = shot.width();
        cs.height = shot.height();
        CpuCompositor cpu(cs);
        cpu.setTransferTable(std::make_shared<const TransferTable>(tf));
        cpu.setWireframes(vp.showBoundingBox(), false);
        const ImageRgba image = renderFrame(pipeline, cpu, vp.camera(), cs.width, cs.height).flattenOver(background);
        const auto encode = [](float c) { return std::clamp(c, 0.0f, 1.0f); };
        double sum = 0.0, max = 0.0;
        std::size_t lit = 0;
        for (int row = 0; row < shot.height(); ++row)
            for (int col = 0; col < shot.width(); ++col) {
                const QRgb q = shot.pixel(col, row);
                const glm::vec4 p = image.at(col, row);
                const double d[3] = {qRed(q) - 255.0 * encode(p.x), qGreen(q) - 255.0 * encode(p.y),
                                     qBlue(q) - 255.0 * encode(p.z)};
                for (double e : d) {
                    sum += e * e;
                    max = std::max(max, std::abs(e));
                }
                lit += qRed(q) != qRed(shot.pixel(0, 0));
            }
        const double rmse = std::sqrt(sum / (3.0 * double(shot.width()) * double(shot.height())));
        qInfo("viewport %dx%d vs the CPU render of the same state: RMSE %.2f / 255, max %.0f / 255",
              shot.width(), shot.height(), rmse, max);
        QVERIFY2(lit > 1000, "the screenshot shows the data");
        QVERIFY(rmse < 2.0);
        // The corner is the background, as ParaView draws 0.1, 0.1, 0.12: 26, 26, 31 (sRGB would be 89, 89, 97).
        const QRgb corner = shot.pixel(0, 0);
        QVERIFY2(std::abs(qRed(corner) - 26) <= 1 && std::abs(qGreen(corner) - 26) <= 1 && std::abs(qBlue(corner) - 31) <= 1,
                 qPrintable(QString("corner %1, %2, %3").arg(qRed(corner)).arg(qGreen(corner)).arg(qBlue(corner))));
    }
};

QTEST_MAIN(ViewportTest)
#include "viewport_test.moc"
