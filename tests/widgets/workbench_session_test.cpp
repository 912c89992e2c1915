// SPDX-License-Identifier: BSD-3-Clause
// Sessions, undo/redo, the title's '*', recent files and the German translation in the workbench, checked
// on the models the window edits. The viewport is a QOpenGLWidget: xcb under Xvfb (skips without DISPLAY).
#include "data/boundary_surface.h"
#include "clip_box_dock.h"
#include "level_dock.h"
#include "main_window.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy_file.h"
#include "io/atomic_file.h"
#include "io/volume_reader.h"
#include "model/preset_export.h"
#include "tf_curve_scene.h"
#include "transfer_function_dock.h"
#include "undo_commands.h"
#include "viewport.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QMouseEvent>
#include <QSettings>
#include <QMenu>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QThreadPool>
#include <QTimer>
#include <QTranslator>
#include <QUndoStack>
#include <QtTest/QtTest>

#include <cmath>
#include <fstream>
#include <random>

using namespace slabcast;

namespace {

/// 400 points of a seeded generator in [0, 1] x [0, 2] x [0, 3] with two fields, as CSV.
void writeCsv(const QString& path) {
    std::mt19937 rng(11);
    auto unit = [&] { return double(rng()) / 4294967296.0; };
    std::ofstream out(path.toStdString());
    out << "x,y,z,density,temperature\n";
    for (int i = 0; i < 400; ++i) {
        const double x = unit(), y = 2.0 * unit(), z = 3.0 * unit();
        out << x << ',' << y << ',' << z << ',' << 1.0 + 9.0 * unit() << ',' << -5.0 + 10.0 * unit() << '\n';
    }
}

bool near(const glm::dvec3& a, const glm::dvec3& b) { return glm::length(a - b) <= 1e-9 * (1.0 + glm::length(a)); }

bool sameCameraApprox(const Camera& a, const Camera& b) {
    return near(a.eye, b.eye) && near(a.centre, b.centre) && near(a.up, b.up) &&
           std::abs(a.viewAngle - b.viewAngle) < 1e-9 && a.projection == b.projection &&
           std::abs(a.parallelScale - b.parallelScale) <= 1e-9 * a.parallelScale;
}

/// A left drag on the viewport from `from` to `to`, as the mouse sends it.
void drag(QWidget* w, QPoint from, QPoint to) {
    QMouseEvent press(QEvent::MouseButtonPress, from, w->mapToGlobal(from), Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(w, &press);
    for (int i = 1; i <= 5; ++i) {
        const QPoint p = from + (to - from) * i / 5;
        QMouseEvent move(QEvent::MouseMove, p, w->mapToGlobal(p), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
        QApplication::sendEvent(w, &move);
    }
    QMouseEvent release(QEvent::MouseButtonRelease, to, w->mapToGlobal(to), Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(w, &release);
}

} // namespace

class WorkbenchSessionTest : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    QString m_data;

    /// Opens m_data (or `path`) and waits until it is shown and, for a plain data file, its background
    /// hierarchy build has ended, so that no load or build lands in a later event-loop turn of the test.
    void openData(MainWindow& window, const QString& path = {}) {
        window.setInteractive(false);
        window.resize(900, 600);
        window.show();
        QSignalSpy spy(&window, &MainWindow::loadFinished);
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        const QString file = path.isEmpty() ? m_data : path;
        window.openFile(file);
        QTRY_VERIFY_WITH_TIMEOUT(!spy.isEmpty(), 120000);
        QVERIFY2(spy.first().at(0).toBool(), qPrintable(spy.first().at(1).toString()));
        if (file.endsWith(".slabh")) return; // a hierarchy file is loaded, not built
        QTRY_VERIFY_WITH_TIMEOUT(!built.isEmpty(), 120000);
        QVERIFY(built.first().at(0).toInt() >= 1);
    }

    /// Opens the session `path` in `window` (shown, not interactive) and waits until it is applied.
    static void openSession(MainWindow& window, const QString& path) {
        window.setInteractive(false);
        window.show();
        QSignalSpy applied(&window, &MainWindow::sessionApplied);
        QCOMPARE(window.openSession(path), QString());
        QTRY_VERIFY_WITH_TIMEOUT(!applied.isEmpty(), 120000);
    }

  private Q_SLOTS:
    void initTestCase() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("no X display (run under xvfb-run with QT_QPA_PLATFORM=xcb)");
        QVERIFY(m_dir.isValid());
        // Recent files and layout go to a throw-away settings folder, not the user's.
        QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, m_dir.filePath("settings"));
        QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, m_dir.filePath("settings"));
        QCoreApplication::setOrganizationName("SlabcastTest");
        QCoreApplication::setApplicationName("workbench_session_test");
        m_data = m_dir.filePath("points.csv");
        writeCsv(m_data);
    }

    void saveAndReopenRestoresTheState() {
        MainWindow window;
        openData(window);
        TransferFunction tf = window.transferFunctionDock()->transferFunction();
        tf.opacities = {{0.0, 0.0}, {0.4, 0.8}, {1.0, 0.1}};
        tf.unitDistance = 0.25;
        window.transferFunctionDock()->applyTransferFunction(tf);
        Bounds box;
        box.min = {0.1, 0.2, 0.3};
        box.max = {0.9, 1.5, 2.5};
        window.clipBoxDock()->setClipBox(box);
        window.levelDock()->setAutoLevel(false);
        window.levelDock()->setBudgetMilliseconds(50);
        window.viewport()->rotateBy(40, -25);
        window.viewport()->zoomBy(0.8);
        // The occupancy is on from the start, with the points' convex hull (a CSV has no cells); off here.
        QVERIFY(window.boundary());
        QCOMPARE(window.boundary()->source, BoundarySurface::Source::ConvexHull);
        QVERIFY(window.occupancyAction()->isChecked());
        QVERIFY(window.viewport()->occupancy());
        QCOMPARE(window.viewport()->boundaryMode(), BoundaryMode::Nearest);
        window.occupancyAction()->setChecked(false);
        QVERIFY(!window.viewport()->occupancy());
        const Camera camera = window.viewport()->camera();
        const QString path = m_dir.filePath("state.slabcast");
        const QString error = window.saveSessionAs(path);
        QVERIFY2(error.isEmpty(), qPrintable(error));
        QVERIFY(!window.hasUnsavedChanges());

        MainWindow other;
        openSession(other, path);
        if (QTest::currentTestFailed()) return;
        QVERIFY(sameCameraApprox(other.viewport()->camera(), camera));
        const TransferFunction back = other.transferFunctionDock()->transferFunction();
        QCOMPARE(back.opacities.size(), std::size_t(3));
        QCOMPARE(back.opacities[1].t, 0.4);
        QCOMPARE(back.opacities[1].opacity, 0.8);
        QCOMPARE(back.unitDistance, 0.25);
        QCOMPARE(back.rangeMin, tf.rangeMin);
        const auto clip = other.clipBoxDock()->clipBox();
        QVERIFY(clip.has_value());
        QVERIFY(near(clip->min, box.min) && near(clip->max, box.max));
        QVERIFY(!other.levelDock()->autoLevel());
        QCOMPARE(other.levelDock()->budgetSpinBox()->value(), 50);

        QCOMPARE(other.sessionPath(), QFileInfo(path).absoluteFilePath());
        QVERIFY(!other.hasUnsavedChanges());
        QVERIFY(!other.occupancyAction()->isChecked());
        QVERIFY(!other.viewport()->occupancy());
        QVERIFY(other.boundary()); // kept, for turning it on again
        // File > Open takes a session as well (issue 19, bug 7): openFile is what its dialog calls.
        MainWindow third;
        third.setInteractive(false);
        third.show();
        QSignalSpy thirdApplied(&third, &MainWindow::sessionApplied);
        third.openFile(path);
        QTRY_VERIFY_WITH_TIMEOUT(!thirdApplied.isEmpty(), 120000);
        QVERIFY(sameCameraApprox(third.viewport()->camera(), camera));
        QCOMPARE(third.sessionPath(), QFileInfo(path).absoluteFilePath());
    }

    // Issue 17: View > Data shape surface is part of what makes a picture. The concave hull is computed on a
    // worker and then drawn; the session records it; reopening the session restores it.
    // Issue 19, missing 8: the render settings of sessions and the CLI, in View > Render settings: they draw the
    // viewport's picture, are saved in the session and come back with it.
    void renderSettingsAreSavedAndRestored() {
        MainWindow window;
        openData(window);
        QMenu* menu = window.renderMenu();
        QVERIFY(menu);
        const auto action = [menu](const QString& name) { return menu->findChild<QAction*>(name); };
        for (const char* name : {"background:dark", "boundary:nearest", "classification:fragment", "slabs:25"})
            QVERIFY2(action(name) && action(name)->isChecked(), name); // the defaults
        QVERIFY(!window.hasUnsavedChanges());
        action("boundary:transparent")->trigger();
        action("classification:vertex")->trigger();
        action("slabs:50")->trigger();
        action("background:white")->trigger();
        QVERIFY(window.hasUnsavedChanges());
        QCOMPARE(window.viewport()->boundaryMode(), BoundaryMode::Transparent);
        QCOMPARE(window.viewport()->classification(), Classification::PerVertex);
        QVERIFY(!action("boundary:nearest")->isChecked());
        const QString path = m_dir.filePath("render.slabcast");
        QCOMPARE(window.saveSessionAs(path), QString());
        const LoadedSession saved = loadSession(path.toStdString());
        QCOMPARE(saved.session.boundary, BoundaryMode::Transparent);
        QCOMPARE(saved.session.classification, Classification::PerVertex);
        QCOMPARE(saved.session.slicing.targetSlabCount.value_or(0), 50);
        QVERIFY(saved.session.background == glm::dvec3(1.0));

        MainWindow other;
        openSession(other, path);
        QMenu* otherMenu = other.renderMenu();
        for (const char* name : {"background:white", "boundary:transparent", "classification:vertex", "slabs:50"})
            QVERIFY2(otherMenu->findChild<QAction*>(name)->isChecked(), name);
        QCOMPARE(other.viewport()->boundaryMode(), BoundaryMode::Transparent);
        QVERIFY(!other.hasUnsavedChanges());
    }

    void surfaceChoiceIsSavedAndRestored() {
        using Kind = SurfaceChoice::Kind;
        MainWindow window;
        openData(window);
        QCOMPARE(window.surfaceChoice().kind, Kind::Auto);
        QVERIFY(window.surfaceAction(Kind::Auto)->isChecked());
        QVERIFY(window.boundary());
        QCOMPARE(window.boundary()->source, BoundarySurface::Source::ConvexHull); // a CSV: no cells
        const std::shared_ptr<const BoundarySurface> own = window.boundary();
        QVERIFY(!window.hasUnsavedChanges());

        window.surfaceAction(Kind::Concave)->trigger();
        QVERIFY(window.surfaceAction(Kind::Concave)->isChecked());
        QVERIFY(!window.surfaceAction(Kind::Auto)->isChecked());
        QCOMPARE(window.surfaceChoice().kind, Kind::Concave);
        QVERIFY(!window.surfaceChoice().alpha);
        QVERIFY(window.hasUnsavedChanges());
        QTRY_VERIFY_WITH_TIMEOUT(window.boundary()->source == BoundarySurface::Source::ConcaveHull, 120000);
        QVERIFY(window.boundary()->usable());
        QCOMPARE(window.viewport()->boundary(), window.boundary());

        const QString path = m_dir.filePath("concave.slabcast");
        QCOMPARE(window.saveSessionAs(path), QString());
        QVERIFY(!window.hasUnsavedChanges());
        const LoadedSession saved = loadSession(path.toStdString());
        QCOMPARE(saved.session.surface.kind, Kind::Concave);
        QVERIFY(!saved.session.surface.alpha);
        // Turning the occupancy off and on again changes the session too (it is saved in it).
        window.occupancyAction()->setChecked(false);
        QVERIFY(window.hasUnsavedChanges());
        window.occupancyAction()->setChecked(true);
        QCOMPARE(window.saveSessionAs(path), QString());

        // Back to auto: the data's own surface at once, nothing to compute.
        window.surfaceAction(Kind::Auto)->trigger();
        QCOMPARE(window.boundary(), own);
        QVERIFY(window.hasUnsavedChanges());
        // A choice overtaken by another before its worker is done is dropped: wait for the workers and the
        // continuations they posted, then only the latest choice is drawn.
        window.surfaceAction(Kind::Concave)->trigger();
        window.surfaceAction(Kind::Convex)->trigger();
        QThreadPool::globalInstance()->waitForDone();
        QCoreApplication::sendPostedEvents();
        QCoreApplication::processEvents();
        QCOMPARE(window.boundary()->source, BoundarySurface::Source::ConvexHull);
        QVERIFY(window.boundary() != own); // the one computed for Convex
        QCOMPARE(window.surfaceChoice().kind, Kind::Convex);

        MainWindow other;
        openSession(other, path);
        if (QTest::currentTestFailed()) return;
        QCOMPARE(other.surfaceChoice().kind, Kind::Concave);
        QVERIFY(other.surfaceAction(Kind::Concave)->isChecked());
        QTRY_VERIFY_WITH_TIMEOUT(other.boundary() && other.boundary()->source == BoundarySurface::Source::ConcaveHull,
                                 120000);
        QCOMPARE(other.viewport()->boundary(), other.boundary());
        QVERIFY(!other.hasUnsavedChanges());
    }

    // Issue 17: a .slabh's stored surface is its auto surface (here the concave hull it was built with, as
    // build --surface concave stores it); another choice is computed from its finest level once it is loaded.
    void slabhStoredSurfaceIsTheAutoSurface() {
        using Kind = SurfaceChoice::Kind;
        const Volume volume = readVolume(m_data.toStdString());
        HierarchyOptions options;
        options.minPoints = 100;
        options.boundary = std::make_shared<const BoundarySurface>(boundaryFor(volume, {Kind::Concave, std::nullopt}));
        QCOMPARE(options.boundary->source, BoundarySurface::Source::ConcaveHull);
        const QString slabh = m_dir.filePath("concave.slabh");
        writeHierarchy(slabh.toStdString(), buildHierarchy(volume, options), {"points.csv", 0, 0});

        MainWindow window;
        openData(window, slabh);
        if (QTest::currentTestFailed()) return;
        QCOMPARE(window.surfaceChoice().kind, Kind::Auto);
        QVERIFY(window.boundary());
        QCOMPARE(window.boundary()->source, BoundarySurface::Source::ConcaveHull);
        const std::shared_ptr<const BoundarySurface> stored = window.boundary();
        window.surfaceAction(Kind::Convex)->trigger();
        QTRY_VERIFY_WITH_TIMEOUT(window.boundary()->source == BoundarySurface::Source::ConvexHull, 120000);
        QCOMPARE(window.viewport()->boundary(), window.boundary());
        window.surfaceAction(Kind::Auto)->trigger();
        QCOMPARE(window.boundary(), stored);
    }

    // Issue 19, bug 6: a session saved with a fixed level reopens on it once the hierarchy has it (while the
    // hierarchy builds, level 0 is all there is), and keeps its refinement cap.
    void fixedLevelAndRefinementCapSurviveASession() {
        const QString data = m_dir.filePath("levels.csv");
        {
            std::mt19937 rng(5);
            std::ofstream out(data.toStdString());
            out << "x,y,z,f\n";
            for (int i = 0; i < 6000; ++i) out << rng() % 1000 << ',' << rng() % 1000 << ',' << rng() % 1000 << ',' << i << '\n';
        }
        MainWindow window;
        window.setInteractive(false);
        window.show();
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        window.openFile(data);
        QTRY_VERIFY_WITH_TIMEOUT(!built.isEmpty(), 120000);
        QVERIFY2(built.first().at(0).toInt() >= 2, "6,000 points give at least two levels");
        window.levelDock()->setFixedLevel(1);
        window.levelDock()->setRefineCap(1);
        QCOMPARE(window.levelDock()->fixedLevel(), 1);
        const QString path = m_dir.filePath("levels.slabcast");
        QCOMPARE(window.saveSessionAs(path), QString());

        MainWindow other;
        other.setInteractive(false);
        other.show();
        QSignalSpy otherBuilt(&other, &MainWindow::hierarchyReady);
        QCOMPARE(other.openSession(path), QString());
        QTRY_VERIFY_WITH_TIMEOUT(!otherBuilt.isEmpty(), 120000);
        QVERIFY(!other.levelDock()->autoLevel());
        QCOMPARE(other.levelDock()->fixedLevel(), 1);
        QCOMPARE(other.levelDock()->refineCap(), 1);
        QCOMPARE(other.levelDock()->table()->selectedItems().first()->row(), 1);
    }

    void corruptSessionLeavesTheStateAndNamesTheFile() {
        MainWindow window;
        openData(window);
        window.viewport()->rotateBy(10, 5);
        const Camera camera = window.viewport()->camera();
        const TransferFunction tf = window.transferFunctionDock()->transferFunction();
        const auto clip = window.clipBoxDock()->clipBox();
        const int steps = window.undoStack()->count();
        // A session cut off in the middle of the camera.
        const QString good = m_dir.filePath("good.slabcast");
        QVERIFY(window.saveSessionAs(good).isEmpty());
        QFile in(good);
        QVERIFY(in.open(QIODevice::ReadOnly));
        const QByteArray text = in.readAll();
        const QString bad = m_dir.filePath("truncated.slabcast");
        QFile out(bad);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(text.left(text.size() / 2));
        out.close();
        window.viewport()->rotateBy(-30, 0); // differs from the good session too
        const Camera moved = window.viewport()->camera();
        Q_UNUSED(camera);

        const QString error = window.openSession(bad);
        QVERIFY(!error.isEmpty());
        QVERIFY2(error.contains("truncated.slabcast"), qPrintable(error));
        QVERIFY(sameCamera(window.viewport()->camera(), moved));
        QVERIFY(sameTransferFunction(window.transferFunctionDock()->transferFunction(), tf));
        QVERIFY(sameClipBox(window.clipBoxDock()->clipBox(), clip));
        QCOMPARE(window.sessionPath(), QFileInfo(good).absoluteFilePath());
        QVERIFY(window.undoStack()->count() >= steps);
    }

    void missingDataFileIsAnErrorWithoutInteraction() {
        // A session whose data file went away: without interaction there is nobody to ask.
        const QString data = m_dir.filePath("gone.csv");
        writeCsv(data);
        const QString path = m_dir.filePath("gone.slabcast");
        {
            MainWindow window;
            window.setInteractive(false);
            window.show();
            QSignalSpy spy(&window, &MainWindow::loadFinished);
            window.openFile(data);
            QTRY_VERIFY_WITH_TIMEOUT(!spy.isEmpty(), 120000);
            QVERIFY(window.saveSessionAs(path).isEmpty());
        }
        QVERIFY(QFile::remove(data));
        MainWindow window;
        openData(window);
        const Camera camera = window.viewport()->camera();
        const QString error = window.openSession(path);
        QVERIFY2(error.contains("gone.csv") && error.contains("gone.slabcast"), qPrintable(error));
        QVERIFY(sameCamera(window.viewport()->camera(), camera));
        QVERIFY(window.sessionPath().isEmpty());
    }

    void applyViewTakesCameraAndTransferFunctionOnly() {
        MainWindow window;
        openData(window);
        TransferFunction tf = window.transferFunctionDock()->transferFunction();
        tf.opacities = {{0.0, 0.3}, {1.0, 0.6}};
        window.transferFunctionDock()->applyTransferFunction(tf);
        window.viewport()->rotateBy(60, 0);
        const Camera camera = window.viewport()->camera();
        const QString path = m_dir.filePath("view.slabcast");
        QVERIFY(window.saveSessionAs(path).isEmpty());

        MainWindow other;
        openData(other);
        other.levelDock()->setBudgetMilliseconds(120);
        const int steps = other.undoStack()->count();
        QCOMPARE(other.applySessionView(path), QString());
        QVERIFY(sameCameraApprox(other.viewport()->camera(), camera));
        QCOMPARE(other.transferFunctionDock()->transferFunction().opacities.size(), std::size_t(2));
        QCOMPARE(other.levelDock()->budgetSpinBox()->value(), 120); // the rest stays
        QCOMPARE(other.undoStack()->count(), steps + 1);             // one undo step
        other.undoStack()->undo();
        QVERIFY(!sameCameraApprox(other.viewport()->camera(), camera));
    }

    void importsAParaViewCamera() {
        MainWindow window;
        openData(window);
        Camera camera = window.viewport()->camera();
        camera.eye += glm::dvec3(0.3, -0.2, 0.5);
        camera.viewAngle = 22.0;
        const QString path = m_dir.filePath("view.pvcc");
        writeFileAtomically(path.toStdString(), paraViewCameraXml(camera));
        const Camera before = window.viewport()->camera();
        QCOMPARE(window.importParaViewCamera(path), QString());
        QVERIFY(sameCameraApprox(window.viewport()->camera(), camera));
        // An undo step (issue 19, bug 10): Undo goes back to the camera before the import, Redo to the import.
        QVERIFY(window.undoStack()->canUndo());
        window.undoStack()->undo();
        QVERIFY(sameCameraApprox(window.viewport()->camera(), before));
        window.undoStack()->redo();
        QVERIFY(sameCameraApprox(window.viewport()->camera(), camera));
        const QString bad = m_dir.filePath("bad.pvcc");
        writeFileAtomically(bad.toStdString(), "<PVCameraConfiguration>");
        QVERIFY(window.importParaViewCamera(bad).contains("bad.pvcc"));
        QVERIFY(sameCameraApprox(window.viewport()->camera(), camera)); // unchanged
    }

    void undoRedoTransferFunctionEdit() {
        MainWindow window;
        openData(window);
        QUndoStack* undo = window.undoStack();
        QCOMPARE(undo->count(), 0);
        const TransferFunction before = window.transferFunctionDock()->transferFunction();
        QDoubleSpinBox* unit = window.transferFunctionDock()->unitDistanceSpinBox();
        unit->setValue(before.unitDistance * 2.0);
        unit->setValue(before.unitDistance * 3.0); // the same spin box: merged into one step
        QCOMPARE(undo->count(), 1);
        QCOMPARE(window.transferFunctionDock()->transferFunction().unitDistance, unit->value());
        const double edited = unit->value();
        undo->undo();
        QVERIFY(sameTransferFunction(window.transferFunctionDock()->transferFunction(), before));
        undo->redo();
        QCOMPARE(window.transferFunctionDock()->transferFunction().unitDistance, edited);
        // A different control is a separate step.
        window.transferFunctionDock()->scene()->addOpacityPoint(0.5, 0.9);
        QCOMPARE(undo->count(), 2);
        undo->undo();
        QCOMPARE(window.transferFunctionDock()->transferFunction().opacities.size(), before.opacities.size());
        QCOMPARE(window.transferFunctionDock()->transferFunction().unitDistance, edited);
    }

    void undoRedoClipBoxChange() {
        MainWindow window;
        openData(window);
        QUndoStack* undo = window.undoStack();
        ClipBoxDock* dock = window.clipBoxDock();
        QVERIFY(!dock->clipBox());
        dock->enableCheckBox()->setChecked(true);
        QCOMPARE(undo->count(), 1);
        const Bounds full = *dock->clipBox();
        dock->boundSpinBox(0)->setValue(full.min.x + 0.2 * (full.max.x - full.min.x));
        dock->boundSpinBox(0)->setValue(full.min.x + 0.3 * (full.max.x - full.min.x));
        QCOMPARE(undo->count(), 2);
        const double x = dock->clipBox()->min.x;
        undo->undo();
        QCOMPARE(dock->clipBox()->min.x, full.min.x);
        undo->undo();
        QVERIFY(!dock->clipBox());
        undo->redo();
        undo->redo();
        QVERIFY(dock->clipBox());
        QCOMPARE(dock->clipBox()->min.x, x);
    }

    void undoRedoCameraDragIsOneStep() {
        MainWindow window;
        openData(window);
        QUndoStack* undo = window.undoStack();
        Viewport* view = window.viewport();
        const Camera before = view->camera();
        drag(view, QPoint(200, 200), QPoint(300, 260));
        QTRY_COMPARE_WITH_TIMEOUT(undo->count(), 1, 120000); // committed at the next event-loop turn
        const Camera after = view->camera();
        QVERIFY(!sameCamera(before, after));
        undo->undo();
        QVERIFY(sameCamera(view->camera(), before));
        undo->redo();
        QVERIFY(sameCamera(view->camera(), after));
        // A click without a move is no step. The window commits a release at the next event-loop turn (a
        // zero-time single shot); one queued after the click runs after that commit, however late.
        drag(view, QPoint(100, 100), QPoint(100, 100));
        bool afterCommit = false;
        QTimer::singleShot(0, &window, [&afterCommit] { afterCommit = true; });
        QTRY_VERIFY_WITH_TIMEOUT(afterCommit, 120000);
        QCOMPARE(undo->count(), 1);
        QVERIFY(sameCamera(view->camera(), after));
    }

    // Issue 19, bug 1: keys in the viewport that are no view keys (a bare Ctrl, Ctrl+Z on its way to Undo)
    // record no camera step, so Undo reaches the edits before the camera moves and Redo stays possible; a view
    // key is one step.
    void undoInTheViewportUndoesTheLastEdit() {
        MainWindow window;
        openData(window);
        QUndoStack* undo = window.undoStack();
        Viewport* view = window.viewport();
        const auto key = [view](int k, Qt::KeyboardModifiers m) {
            QKeyEvent press(QEvent::KeyPress, k, m);
            QApplication::sendEvent(view, &press);
            QKeyEvent release(QEvent::KeyRelease, k, m);
            QApplication::sendEvent(view, &release);
        };
        const auto settle = [&window] { // the window commits a camera step at the next event-loop turn
            bool done = false;
            QTimer::singleShot(0, &window, [&done] { done = true; });
            QTRY_VERIFY_WITH_TIMEOUT(done, 120000);
        };
        const Camera start = view->camera();
        window.transferFunctionDock()->unitDistanceSpinBox()->setValue(0.5); // an edit
        QCOMPARE(undo->count(), 1);
        key(Qt::Key_X, Qt::NoModifier); // a view key: one camera step after it
        settle();
        QCOMPARE(undo->count(), 2);
        key(Qt::Key_Control, Qt::ControlModifier); // the bare modifier: nothing
        settle();
        QCOMPARE(undo->count(), 2);
        // Ctrl+Z: its key press may reach the viewport in the same turn as the shortcut's undo. It used to be
        // recorded as a camera move from the view after X to the view the undo restored: a new step, Redo gone,
        // and the next Ctrl+Z flipping back.
        {
            QKeyEvent press(QEvent::KeyPress, Qt::Key_Z, Qt::ControlModifier);
            QApplication::sendEvent(view, &press);
            undo->undo();
        }
        settle();
        QCOMPARE(undo->count(), 2);
        QCOMPARE(undo->index(), 1);
        QVERIFY(undo->canRedo());
        QVERIFY(sameCamera(view->camera(), start));
        undo->undo(); // and the edit before it
        QCOMPARE(undo->index(), 0);
    }

    void titleShowsUnsavedChanges() {
        MainWindow window;
        openData(window);
        QVERIFY(window.windowTitle().contains("points.csv"));
        QVERIFY(window.windowTitle().contains("[*]"));
        QVERIFY(!window.isWindowModified());
        window.viewport()->rotateBy(5, 5); // not through an event: not recorded
        window.levelDock()->setBudgetMilliseconds(77);
        QVERIFY(window.isWindowModified());
        const QString path = m_dir.filePath("title.slabcast");
        QVERIFY(window.saveSessionAs(path).isEmpty());
        QVERIFY(!window.isWindowModified());
        QVERIFY(window.windowTitle().contains("title.slabcast"));
        window.transferFunctionDock()->unitDistanceSpinBox()->setValue(0.5);
        QVERIFY(window.isWindowModified());
        window.undoStack()->undo(); // back to the saved state
        QVERIFY(!window.isWindowModified());
    }

    // Issue 19, bug 10: a demo scene cannot be saved as a session, so a change does not mark it unsaved.
    void demoSceneIsNeverMarkedUnsaved() {
        MainWindow window;
        window.setInteractive(false);
        window.show();
        QSignalSpy loaded(&window, &MainWindow::loadFinished);
        window.openDemo("halos", 3000);
        QTRY_VERIFY_WITH_TIMEOUT(!loaded.isEmpty(), 120000);
        QVERIFY(loaded.first().at(0).toBool());
        window.levelDock()->setBudgetMilliseconds(77);
        QVERIFY(window.hasUnsavedChanges()); // the state changed...
        QVERIFY(!window.isWindowModified()); // ...but there is nothing to save it as
    }

    // A session of a demo scene, as slabcast-cli render demo:... --save-session writes it, opens with the
    // scene's options and the session's view.
    void demoSessionOpensTheSceneItNames() {
        const Volume scene = generateDemoScene({.scene = DemoScene::BoundaryLayer, .points = 2000});
        Session session = defaultSession(scene, 1);
        session.dataFile = scene.sourcePath; // "demo:boundary-layer?points=2000&seed=1"
        QCOMPARE(QString::fromStdString(session.field), QString("speed"));
        session.camera = Camera::axisView(Bounds{{-1, -1, -0.2}, {1, 1, 0.2}}, ViewAxis::MinusZ);
        const QString path = m_dir.filePath("demo.slabcast");
        saveSession(path.toStdString(), session);
        MainWindow window;
        openSession(window, path);
        QVERIFY(window.currentVolume());
        QCOMPARE(window.currentVolume()->pointCount(), std::size_t(11 * 33 * 6)); // the grid nearest 2000
        // The cells' boundary: the post stays a hole (the workbench keeps the surface, not the cells).
        QTRY_VERIFY_WITH_TIMEOUT(window.viewport()->boundary(), 120000);
        QCOMPARE(window.viewport()->boundary()->source, BoundarySurface::Source::Cells);
        const int field = window.transferFunctionDock()->currentField();
        QCOMPARE(QString::fromStdString(window.currentVolume()->fields[std::size_t(field)].name), QString("speed"));
        QVERIFY(sameCameraApprox(window.viewport()->camera(), session.camera));
        // A description it cannot read changes nothing and says what is wrong.
        session.dataFile = "demo:boundary-layer?points=lots";
        saveSession(path.toStdString(), session);
        const QString error = window.openSession(path);
        QVERIFY2(error.contains("points=lots"), qPrintable(error));
        QCOMPARE(window.currentVolume()->pointCount(), std::size_t(11 * 33 * 6));
    }

    void recentFilesKeepTheNewestEight() {
        QSettings().remove("recentFiles");
        MainWindow window;
        openData(window);
        QCOMPARE(MainWindow::recentFiles().value(0), QFileInfo(m_data).absoluteFilePath());
        for (int i = 0; i < 10; ++i)
            QVERIFY(window.saveSessionAs(m_dir.filePath(QString("recent%1.slabcast").arg(i))).isEmpty());
        const QStringList files = MainWindow::recentFiles();
        QCOMPARE(files.size(), MainWindow::kMaxRecentFiles);
        QCOMPARE(files.first(), QFileInfo(m_dir.filePath("recent9.slabcast")).absoluteFilePath());
        QCOMPARE(files.last(), QFileInfo(m_dir.filePath("recent2.slabcast")).absoluteFilePath());
        QVERIFY(!files.contains(QFileInfo(m_data).absoluteFilePath()));
    }

    void germanTranslationLoads() {
        QTranslator translator;
        QVERIFY2(translator.load(SLABCAST_QM), SLABCAST_QM);
        QCOMPARE(translator.translate("slabcast::MainWindow", "&File"), QString("&Datei"));
        QCOMPARE(translator.translate("slabcast::MainWindow", "&Undo"), QString::fromUtf8("&Rückgängig"));
        QCOMPARE(translator.translate("slabcast::MainWindow", "Open &Session..."), QString::fromUtf8("&Sitzung öffnen..."));
        QCOMPARE(translator.translate("slabcast::MainWindow", "Data &shape (occupancy)"), QString("Daten&form (Belegung)"));
        QCOMPARE(translator.translate("slabcast::MainWindow", "Con&cave hull"), QString::fromUtf8("&Konkave Hülle"));
        QCOMPARE(translator.translate("slabcast::MainWindow", "Colour &legend"), QString("Farb&legende"));
        QCOMPARE(translator.translate("slabcast::MainWindow", "&Help"), QString("&Hilfe"));
        QVERIFY(translator.translate("slabcast::MainWindow", MainWindow::controlsText().toUtf8().constData())
                    .contains(QString::fromUtf8("Rechte Maustaste ziehen")));
    }
};

QTEST_MAIN(WorkbenchSessionTest)
#include "workbench_session_test.moc"
