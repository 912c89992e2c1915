// SPDX-License-Identifier: BSD-3-Clause
// The viewport meshes off the GUI thread (GL: xcb under Xvfb; skipped without a display or OpenGL 3.3):
// the event loop keeps turning while a 300K-point level meshes, a burst of camera changes ends with
// exactly the last camera drawn, Auto refines from the coarsest level to the finest, a colour-only
// transfer-function edit needs no worker frame while an opacity edit re-delivers the cached meshes, and
// destroying the viewport mid-frame leaves no thread behind.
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
#include <memory>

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

/// Shows `vp` and waits for its first paint; false when there is no OpenGL 3.3 to draw with.
bool showAndInitialize(Viewport& vp) {
    vp.resize(320, 240);
    vp.show();
    if (!QTest::qWaitForWindowExposed(&vp)) return false;
    QTest::qWait(20);
    return !vp.renderer().isEmpty();
}
} // namespace

class ViewportTest : public QObject {
    Q_OBJECT
  private:
    std::shared_ptr<const Volume> m_fine;   // 300,000 points
    std::shared_ptr<const Volume> m_coarse; // 20,000 points, same fields

    /// A left drag of up to `moves` moves 10 ms apart, ended early once `untilFrames` frames were drawn;
    /// returns the frames drawn before the release.
    static qsizetype drag(Viewport& vp, int moves, qsizetype untilFrames) {
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        const auto send = [&vp](QEvent::Type type, QPoint p, Qt::MouseButton button, Qt::MouseButtons buttons) {
            QMouseEvent event(type, QPointF(p), QPointF(vp.mapToGlobal(p)), button, buttons, Qt::NoModifier);
            QCoreApplication::sendEvent(&vp, &event);
        };
        QPoint p(100, 100);
        send(QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
        for (int i = 0; i < moves && frames.size() < untilFrames; ++i) {
            p += QPoint(2, 1);
            send(QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton);
            QTest::qWait(10);
        }
        const qsizetype during = frames.size();
        send(QEvent::MouseButtonRelease, p, Qt::LeftButton, Qt::NoButton);
        return during;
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
        QVERIFY(frames.wait(120000));
        ticker.stop();
        const auto stats = frames.first().at(1).value<FrameStats>();
        qInfo("300K-point frame: %.0f ms of meshing, %d ticks of a 10 ms timer while it was in flight",
              stats.totalSeconds * 1000.0, ticksInFlight);
        QVERIFY(stats.complete);
        QVERIFY(stats.points > 0);
        QVERIFY(stats.triangles > 0);
        QCOMPARE(frames.first().at(0).toInt(), 0);
        // A GUI thread blocked by the meshing would not have turned its event loop in between.
        QVERIFY2(ticksInFlight >= 3, qPrintable(QString::number(ticksInFlight)));
        QVERIFY(vp.lastDrawnCamera().has_value());
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));
    }

    void burstOfCameraChangesDrawsTheLast() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(false, 0, 0.033);
        vp.setLevels({m_fine}, true);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QVERIFY(frames.wait(120000));
        frames.clear();
        const Camera first = vp.camera();
        for (int i = 0; i < 50; ++i) {
            vp.rotateBy(7.0, 3.0); // perspective: every one needs new meshes
            QCoreApplication::processEvents(); // submits it, stopping the one in flight
            if (i % 10 == 9) QTest::qWait(3);
        }
        QVERIFY(!sameCamera(first, vp.camera()));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), 120000);
        QVERIFY(!frames.isEmpty());
        QVERIFY(frames.size() < 50); // cancelled and coalesced, not 50 frames one after the other
        QVERIFY(vp.lastDrawnCamera().has_value());
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));
        QVERIFY(frames.last().at(1).value<FrameStats>().complete);
    }

    // Issue 10, faults survived: 1,000 view changes while the 300K-point level meshes, one per event-loop
    // turn (each submits its frame and stops the one in flight). Stricter than the burst above: not one
    // stale frame may be drawn, only the last view, once; a frame is in flight throughout; no thread is
    // left behind.
    void thousandRapidViewChangesDrawOnlyTheLast() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(false, 0, 0.033);
        vp.setLevels({m_fine}, true);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QVERIFY(frames.wait(120000));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), 120000);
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
        int notInFlight = 0;
        QElapsedTimer burst;
        burst.start();
        for (int i = 0; i < 1000; ++i) {
            vp.rotateBy(i % 2 ? 5.0 : -3.0, i % 3 ? 2.0 : -1.0); // perspective: every view needs new meshes
            QCoreApplication::processEvents(); // submits it, stopping the one in flight
            if (!vp.framePending()) ++notInFlight;
        }
        const Camera last = vp.camera();
        qInfo("1,000 view changes in %lld ms, all while a frame was queued or meshing", burst.elapsed());
        QVERIFY(!sameCamera(first, last));
        QCOMPARE(notInFlight, 0);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), 120000);
        disconnect(connection);
        QCOMPARE(staleDrawn, 0);
        QCOMPARE(frames.size(), qsizetype(1)); // 999 stale frames cancelled, none drawn
        QCOMPARE(int(drawn.size()), 1);
        QVERIFY(sameCamera(drawn.back(), last));
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), last));
        const auto stats = frames.last().at(1).value<FrameStats>();
        QVERIFY(stats.complete);
        QVERIFY(!stats.reusedMeshes);
        QCOMPARE(frames.last().at(0).toInt(), 0);
        QCOMPARE(threadCount(), threadsBefore);
    }

    void autoRefinesFromCoarsestToFinest() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(true, 0, 0.033);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        QSignalSpy idle(&vp, &Viewport::idle);
        vp.setLevels({m_fine, m_coarse}, true);
        QVERIFY(idle.wait(120000));
        QCOMPARE(vp.lastLevel(), 0); // idle only once refined to the finest
        QVERIFY(!vp.framePending());
        QCOMPARE(idle.size(), 1);
        QVERIFY(frames.size() >= 2);
        QCOMPARE(frames.first().at(0).toInt(), 1); // the coarse level first
        QCOMPARE(frames.last().at(0).toInt(), 0);  // then the finest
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
        QVERIFY(idle.wait(120000));
        QCOMPARE(vp.lastLevel(), 1);
        for (const QList<QVariant>& f : frames) QCOMPARE(f.at(0).toInt(), 1); // never the finest
        // The old overload keeps the cap.
        vp.setLevelChoice(true, 0, 0.05);
        QCOMPARE(vp.refineCap(), 1);
        QVERIFY(idle.wait(120000));
        QCOMPARE(vp.lastLevel(), 1);
        // Lifting the cap refines to the finest.
        idle.clear();
        vp.setLevelChoice(true, 0, 0.033, 0);
        QTRY_VERIFY_WITH_TIMEOUT(!idle.isEmpty() && vp.lastLevel() == 0, 120000);
        // A cap beyond the coarsest level draws the coarsest.
        idle.clear();
        vp.setLevelChoice(true, 0, 0.033, 7);
        QTRY_VERIFY_WITH_TIMEOUT(!idle.isEmpty() && vp.lastLevel() == 1, 120000);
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

    void boundingBoxWireframeToggles() {
        Viewport vp;
        QVERIFY(vp.showBoundingBox()); // default on
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_coarse, 0.05));
        vp.setLevelChoice(false, 0, 0.033);
        QSignalSpy idle(&vp, &Viewport::idle);
        vp.setLevels({m_coarse}, true);
        QVERIFY(idle.wait(120000));
        vp.viewIsometric(); // the box's edges are not hidden behind one another
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), 120000);
        const QImage with = vp.grabFramebuffer();
        vp.setShowBoundingBox(false);
        QVERIFY(!vp.showBoundingBox());
        // The buffered frame is composited again (in chunks; slow under a sanitizer on a busy machine).
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), 60000);
        const QImage without = vp.grabFramebuffer();
        QCOMPARE(with.size(), without.size());
        int different = 0;
        for (int y = 0; y < with.height(); ++y)
            for (int x = 0; x < with.width(); ++x)
                if (with.pixel(x, y) != without.pixel(x, y)) ++different;
        QVERIFY2(different > 50, qPrintable(QString("%1 pixels differ").arg(different)));
        vp.setShowBoundingBox(true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), 60000);
        const QImage again = vp.grabFramebuffer();
        QVERIFY(again == with); // the same frame, with the box again
    }

    void dragShowsCoarseFramesThenRefines() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(true, 0, 0.033);
        vp.setLevels({m_fine, m_coarse}, true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && vp.lastLevel() == 0, 120000);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        const qsizetype duringDrag = drag(vp, 2000, 5);
        qInfo("%lld frames drawn during the drag", qint64(duringDrag));
        // Navigation frames are not all stopped by the next move: the user sees the view turn, coarse.
        QVERIFY(duringDrag >= 1);
        for (qsizetype i = 0; i < duringDrag; ++i) QCOMPARE(frames.at(i).at(0).toInt(), 1);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && vp.lastLevel() == 0, 120000);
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
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing() && vp.lastLevel() == 0, 60000);
        std::vector<FrameStats> stats;
        connect(&vp, &Viewport::frameRendered, this,
                [&](int, const FrameStats& s, double) { stats.push_back(s); });
        const auto send = [&vp](QEvent::Type type, QPoint p, Qt::MouseButton button, Qt::MouseButtons buttons) {
            QMouseEvent event(type, QPointF(p), QPointF(vp.mapToGlobal(p)), button, buttons, Qt::NoModifier);
            QCoreApplication::sendEvent(&vp, &event);
        };
        // One pixel per move (3/4 of a degree here: the viewport's height is half a turn), each move waiting
        // for its frame: a slow drag.
        QPoint p(100, 100);
        send(QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
        for (int i = 0; i < 12; ++i) {
            p += QPoint(1, 0);
            const std::size_t before = stats.size();
            send(QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton);
            QTRY_VERIFY_WITH_TIMEOUT(stats.size() > before, 30000);
        }
        const std::size_t during = stats.size();
        send(QEvent::MouseButtonRelease, p, Qt::LeftButton, Qt::NoButton);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), 60000);
        const auto coherent = std::count_if(stats.begin(), stats.begin() + std::ptrdiff_t(during),
                                            [](const FrameStats& s) { return s.coherent; });
        qInfo("%lld of %zu drag frames coherent", qint64(coherent), during);
        QVERIFY(coherent >= 4);
        QVERIFY(stats.size() > during);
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
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing() && vp.lastLevel() == 0, 60000);
        QCOMPARE(vp.lastDivisor(), 1); // not a navigation frame
        std::vector<int> divisors;
        connect(&vp, &Viewport::frameRendered, this, [&] { divisors.push_back(vp.lastDivisor()); });
        const qsizetype during = drag(vp, 400, 4);
        QVERIFY(during >= 2);
        QCOMPARE(*std::max_element(divisors.begin(), divisors.begin() + during), Viewport::kMaxNavigationDivisor);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), 60000);
        QCOMPARE(vp.lastDivisor(), 1);
        QVERIFY(sameCamera(*vp.lastDrawnCamera(), vp.camera()));

        vp.setReducedResolutionWhileNavigating(false);
        divisors.clear();
        const qsizetype off = drag(vp, 400, 3);
        QVERIFY(off >= 1);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && !vp.compositing(), 60000);
        for (int d : divisors) QCOMPARE(d, 1);
    }

    void slowNavigationFramesAreNotStarvedByMoves() {
        // One 300K-point level and a generous budget (1 s): each navigation frame meshes for longer than the
        // 10 ms between moves. Were each move to stop the frame in flight, none would be drawn until the
        // release; a navigation frame younger than twice the budget runs to its end instead.
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        vp.setTransferFunction(rampFor(*m_fine, 0.5));
        vp.setLevelChoice(true, 0, 1.0);
        vp.setLevels({m_fine}, true);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending() && vp.lastLevel() == 0, 120000);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        // Up to 20 s of moves: more than enough for one frame, never enough were each one stopped.
        const qsizetype duringDrag = drag(vp, 2000, 2);
        qInfo("%lld frames drawn during the drag", qint64(duringDrag));
        QVERIFY(duringDrag >= 1);
        QVERIFY(!frames.first().at(1).value<FrameStats>().reusedMeshes);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), 120000);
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
        QVERIFY(frames.wait(60000));
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), 60000);
        frames.clear();

        tf.colors.front().rgb = glm::dvec3(1.0, 0.0, 0.0); // same opacity: same culling, no worker frame
        vp.setTransferFunction(tf);
        QVERIFY(!vp.framePending());
        QTest::qWait(50);
        QVERIFY(frames.isEmpty());

        tf.opacities.back().opacity = 0.9; // culling changes: the cached meshes are re-delivered
        vp.setTransferFunction(tf);
        QVERIFY(vp.framePending());
        QVERIFY(frames.wait(60000));
        QVERIFY(frames.first().at(1).value<FrameStats>().reusedMeshes);
    }

    // A 300K-point frame is composited over several paints (each ~15 ms of slabs, then update()), the event
    // loop turning between them, and the final image equals a one-go composite of the same frame.
    void largeFrameCompositesOverSeveralPaints() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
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
        QVERIFY(frames.wait(120000));
        turns.stop();
        const int paints = vp.compositePaints();
        qInfo("300K composite: %d paints, %d event-loop turns in between", paints, turnsWhileCompositing);
        QVERIFY2(paints >= 2, "the composite was not spread over several paints");
        QVERIFY(turnsWhileCompositing >= paints - 1);
        QVERIFY(!vp.compositing());
        const QImage chunked = vp.grabFramebuffer();
        // A second composite of the same buffered frame (restarted, chunked anew) gives the same image; that a
        // resumed composite equals a one-pass one is GlCompositorTest.ResumedFrameEqualsOnePassAndTextureStaysComplete.
        vp.setTransferFunction(rampFor(*m_fine, 0.5)); // same table values: composited anew, no worker frame
        QVERIFY(vp.compositing());
        QTRY_VERIFY_WITH_TIMEOUT(!vp.compositing(), 120000);
        const QImage again = vp.grabFramebuffer();
        QCOMPARE(again, chunked);
        QVERIFY(!chunked.isNull());
    }

    void opacityEditDoesNotStopTheFrameInFlight() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        TransferFunction tf = rampFor(*m_fine, 0.5);
        vp.setTransferFunction(tf);
        vp.setLevelChoice(false, 0, 0.033);
        QSignalSpy frames(&vp, &Viewport::frameRendered);
        vp.setLevels({m_fine}, true);
        QCoreApplication::processEvents(); // the 300K frame meshes now
        QVERIFY(vp.framePending());
        tf.opacities.back().opacity = 0.8;
        vp.setTransferFunction(tf);
        QTRY_VERIFY_WITH_TIMEOUT(!vp.framePending(), 120000);
        // The first frame finished its meshing (had it been stopped, the second would have meshed anew);
        // the second re-culled its meshes. (The first may never be shown: the second can arrive before the
        // next paint.)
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
        QTest::qWait(50);
        const int before = threadCount();
        auto* vp = new Viewport;
        if (!showAndInitialize(*vp)) {
            delete vp;
            QSKIP("no OpenGL 3.3");
        }
        QSignalSpy frames(vp, &Viewport::frameRendered);
        vp->setTransferFunction(rampFor(*m_fine, 0.5));
        vp->setLevelChoice(false, 0, 0.033);
        vp->setLevels({m_fine}, true);
        QCoreApplication::processEvents(); // submitted: the worker meshes now
        QTest::qWait(5);
        QVERIFY(vp->framePending());
        QVERIFY(frames.isEmpty());
        QElapsedTimer clock;
        clock.start();
        delete vp;
        qInfo("destroyed mid-frame in %lld ms", qint64(clock.elapsed()));
        QTRY_VERIFY_WITH_TIMEOUT(threadCount() <= before, 5000);
    }

    // The viewport's picture is slabcast-cli render's picture of the same state: the same pipeline and
    // transfer function through the CPU compositor (what render uses without a display), flattened over the
    // background and sRGB-encoded as the viewport does, against the viewport's framebuffer.
    void screenshotMatchesTheRenderOfTheSameState() {
        Viewport vp;
        if (!showAndInitialize(vp)) QSKIP("no OpenGL 3.3");
        const TransferFunction tf = rampFor(*m_coarse, 0.8);
        vp.setTransferFunction(tf);
        vp.setLevelChoice(false, 0, 0.033);
        const glm::dvec3 background(0.1, 0.1, 0.12);
        vp.setBackground(background);
        QSignalSpy idle(&vp, &Viewport::idle);
        vp.setLevels({m_coarse}, true);
        QVERIFY(idle.wait(60000));
        QTest::qWait(50);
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
        const auto encode = [](float c) {
            c = std::clamp(c, 0.0f, 1.0f);
            return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
        };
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
    }
};

QTEST_MAIN(ViewportTest)
#include "viewport_test.moc"
