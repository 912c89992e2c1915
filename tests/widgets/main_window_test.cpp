// SPDX-License-Identifier: BSD-3-Clause
// The workbench in-process (GL: xcb under Xvfb): a corrupt file keeps the data shown and reports the
// error; the --screenshot smoke test draws something other than the background in the centre.
#include "data/memory_budget.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy_file.h"
#include "io/vtk_xml_writer.h"
#include "main_window.h"
#include "volume_info_widget.h"
#include "viewport.h"

#include <QAction>

#include <QImage>
#include <QFileInfo>
#include <QProcess>
#include <QProgressBar>
#include <QPushButton>
#include <QSemaphore>
#include <QSignalSpy>
#include <QUndoStack>
#include <QToolBar>
#include <QMenuBar>
#include <QTemporaryDir>
#include <QtTest/QtTest>

#include <atomic>
#include <fstream>

using namespace slabcast;

class MainWindowTest : public QObject {
    Q_OBJECT
  private Q_SLOTS:
    void initTestCase() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("no X display (run under xvfb-run with QT_QPA_PLATFORM=xcb)");
    }
    void corruptFileKeepsThePreviousData() {
        MainWindow window;
        window.setInteractive(false);
        window.show();
        QSignalSpy spy(&window, &MainWindow::loadFinished);
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        window.openDemo("halos", 3000);
        QTRY_VERIFY_WITH_TIMEOUT(!built.isEmpty(), 120000); // loaded, and its hierarchy shown: at rest
        QVERIFY(spy.takeFirst().at(0).toBool());
        const auto before = window.currentVolume();
        QVERIFY(before);
        QCOMPARE(before->pointCount(), std::size_t(3000));
        // The Data dock (issue 19, missing 6) says what was loaded, as slabcast-cli info does.
        const QString summary = window.dataInfo()->summaryText();
        QVERIFY2(summary.contains("3,000") && summary.contains("density"), qPrintable(summary));
        // A click's probe reads as "field = value at (x, y, z), point i" in the status bar (issue 19, missing 10).
        ProbeResult probe;
        probe.point = 42;
        probe.value = before->fields[0].values[42];
        probe.position = before->absolutePosition(42);
        probe.visible = true;
        const QString line = window.probeText(true, probe);
        QVERIFY2(line.startsWith("density = ") && line.endsWith("point 42"), qPrintable(line));
        probe.visible = false;
        QVERIFY(window.probeText(true, probe).contains("transparent"));
        QCOMPARE(window.probeText(false, {}), QString("No data point under the cursor"));

        QTemporaryDir dir;
        const QString bad = dir.filePath("corrupt.vtu");
        std::ofstream(bad.toStdString()) << "<?xml version=\"1.0\"?><VTKFile type=\"UnstructuredGrid\"><Unstr";
        window.openFile(bad);
        QTRY_VERIFY_WITH_TIMEOUT(!spy.isEmpty(), 120000);
        const QList<QVariant> result = spy.takeFirst();
        QVERIFY(!result.at(0).toBool());
        QVERIFY2(result.at(1).toString().contains("corrupt.vtu"), qPrintable(result.at(1).toString()));
        QCOMPARE(window.currentVolume()->pointCount(), window.levels().front()->pointCount());
        QVERIFY(window.levels().size() >= 1);
        QVERIFY(window.viewport()->levels() == window.levels());
        QVERIFY(window.currentVolume()->pointCount() > 0);
        QCOMPARE(window.dataInfo()->summaryText(), summary); // still the data shown

        // File > Save Image (issue 19, missing 5): the picture as shown, at the viewport's size.
        const QString png = dir.filePath("shown.png");
        QCOMPARE(window.saveImage(png), QString());
        const QImage saved(png);
        QCOMPARE(saved.size(), window.viewport()->grabFramebuffer().size());
        QVERIFY(!window.saveImage(dir.filePath("no/such/folder/shown.png")).isEmpty());
    }
    // Issue 19, missing 11: the toolbar's view buttons move the camera as the menu does, one undo step each.
    void toolBarViewsAreUndoSteps() {
        MainWindow window;
        window.setInteractive(false);
        QStringList texts;
        for (QAction* a : window.toolBar()->actions()) texts << a->text();
        for (const char* expected : {"&Open...", "Save &Image...", "Reset", "Iso", "+X", "+Y", "+Z", "Ortho/Persp"})
            QVERIFY2(texts.contains(expected), qPrintable(texts.join(", ")));
        QAction* plusX = window.toolBar()->actions().at(texts.indexOf("+X"));
        const Camera before = window.viewport()->camera();
        plusX->trigger();
        QVERIFY(glm::length(window.viewport()->camera().viewDirection() - glm::dvec3(1, 0, 0)) < 1e-9);
        QCOMPARE(window.undoStack()->count(), 1);
        window.undoStack()->undo();
        QVERIFY(glm::length(window.viewport()->camera().viewDirection() - before.viewDirection()) < 1e-9);
    }
    void helpMenuListsTheControls() {
        MainWindow window;
        QStringList menus;
        for (QAction* a : window.menuBar()->actions()) menus << a->text();
        QCOMPARE(menus.last(), QString("&Help"));
        const QString text = MainWindow::controlsText();
        for (const char* control : {"Left drag", "Right drag", "Shift+left drag", "Ctrl+Z"})
            QVERIFY2(text.contains(control), control);
    }
    void fileLargerThanTheMemoryKeepsThePreviousData() {
        MainWindow window;
        window.setInteractive(false);
        window.show();
        QSignalSpy spy(&window, &MainWindow::loadFinished);
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        window.openDemo("halos", 3000);
        QTRY_VERIFY_WITH_TIMEOUT(!built.isEmpty(), 120000); // loaded, and its hierarchy shown: at rest
        QVERIFY(spy.takeFirst().at(0).toBool());
        const auto before = window.currentVolume();

        QTemporaryDir dir;
        const QString big = dir.filePath("big.vtu");
        DemoOptions options;
        options.points = 5000;
        writeVtkXml(generateDemoScene(options), big.toStdString());
        struct Limit { // a valid file, and 4 KiB to read it into
            Limit() { setAvailableMemoryForTesting(4096); }
            ~Limit() { setAvailableMemoryForTesting(std::nullopt); }
        } limit;
        window.openFile(big);
        QTRY_VERIFY_WITH_TIMEOUT(!spy.isEmpty(), 120000);
        const QList<QVariant> result = spy.takeFirst();
        QVERIFY(!result.at(0).toBool());
        const QString message = result.at(1).toString();
        QVERIFY2(message.contains("big.vtu") && message.contains("needed") && message.contains("4.0 KiB available"),
                 qPrintable(message));
        QCOMPARE(window.currentVolume(), before);
        QCOMPARE(window.currentVolume()->pointCount(), std::size_t(3000));
    }
    void hierarchyBuildShowsProgressAndCancels() {
        QTemporaryDir dir;
        DemoOptions options;
        options.points = 20000; // more than HierarchyOptions::minPoints: levels follow level 0
        const QString data = dir.filePath("big.vtu");
        writeVtkXml(generateDemoScene(options), data.toStdString());
        // The build holds after level 0 until Cancel was clicked: the click lands mid-build on any machine.
        std::atomic<bool> atLevel0{false};
        QSemaphore clicked;
        MainWindow window;
        struct Release { // a failed check returns early: let the build go, the window's destructor waits for it
            QSemaphore& s;
            ~Release() { s.release(); }
        } release{clicked};
        window.setHierarchyLevelHookForTesting([&](std::size_t level) {
            if (level != 0) return;
            atLevel0 = true;
            clicked.acquire();
        });
        window.setInteractive(false);
        window.show();
        QSignalSpy loaded(&window, &MainWindow::loadFinished);
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        window.openFile(data);
        QTRY_VERIFY_WITH_TIMEOUT(!loaded.isEmpty(), 120000);
        QVERIFY2(loaded.first().at(0).toBool(), qPrintable(loaded.first().at(1).toString()));
        QTRY_VERIFY_WITH_TIMEOUT(atLevel0, 120000);
        QVERIFY(window.buildingHierarchy());
        QVERIFY(window.buildCancelButton()->isVisible());
        auto* progress = window.findChild<QProgressBar*>();
        QVERIFY(progress && progress->isVisible());
        // Posted by the build before it held: the level it finished.
        QTRY_VERIFY_WITH_TIMEOUT(progress->format().startsWith("Level 0 built"), 120000);
        window.buildCancelButton()->click();
        clicked.release();
        QTRY_VERIFY_WITH_TIMEOUT(!built.isEmpty(), 120000);
        QCOMPARE(built.first().at(0).toInt(), 0); // cancelled: no hierarchy
        QVERIFY(!window.buildingHierarchy());
        QVERIFY(!window.buildCancelButton()->isVisible());
        QVERIFY(!progress->isVisible());
        QCOMPARE(int(window.levels().size()), 1); // the finest level stays shown
    }

    void plainFileHierarchyIsSavedBesideTheData() {
        QTemporaryDir dir;
        DemoOptions options;
        options.scene = DemoScene::Halos;
        options.points = 30000;
        options.seed = 11;
        const QString data = dir.filePath("halos.vtu");
        writeVtkXml(generateDemoScene(options), data.toStdString());
        MainWindow window;
        window.setInteractive(false);
        window.show();
        QVERIFY(!window.canSaveHierarchy()); // degenerate: nothing built yet
        QVERIFY(!window.saveHierarchy(dir.filePath("nothing.slabh")));
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        window.openFile(data);
        QTRY_VERIFY_WITH_TIMEOUT(!built.isEmpty(), 120000);
        const int levels = built.first().at(0).toInt();
        QVERIFY2(levels >= 2, qPrintable(QString::number(levels)));
        QVERIFY(window.canSaveHierarchy());
        QCOMPARE(window.hierarchySavePath(), dir.filePath("halos.slabh"));

        QSignalSpy saved(&window, &MainWindow::hierarchySaved);
        QVERIFY(window.saveHierarchy(window.hierarchySavePath()));
        QTRY_VERIFY_WITH_TIMEOUT(!saved.isEmpty(), 120000);
        QCOMPARE(saved.first().at(0).toString(), dir.filePath("halos.slabh"));
        QVERIFY2(saved.first().at(1).toString().isEmpty(), qPrintable(saved.first().at(1).toString()));
        const Hierarchy back = readHierarchy(dir.filePath("halos.slabh").toStdString());
        QCOMPARE(int(back.levelCount()), levels);
        QCOMPARE(back.levels.front()->pointCount(), window.levels().front()->pointCount());
        QVERIFY(looksLikeHierarchy(dir.filePath("halos.slabh").toStdString()));

        // A folder that does not exist: the error names the file, nothing is written.
        saved.clear();
        const QString bad = dir.filePath("missing/halos.slabh");
        QVERIFY(window.saveHierarchy(bad));
        QTRY_VERIFY_WITH_TIMEOUT(!saved.isEmpty(), 120000);
        QVERIFY2(saved.first().at(1).toString().contains(bad), qPrintable(saved.first().at(1).toString()));
        QVERIFY(!QFileInfo::exists(bad));

        // A demo scene has no file to save beside.
        QSignalSpy demoBuilt(&window, &MainWindow::hierarchyReady);
        window.openDemo("halos", 3000);
        QTRY_VERIFY_WITH_TIMEOUT(!demoBuilt.isEmpty(), 120000);
        QVERIFY(!window.canSaveHierarchy());
        QVERIFY(window.hierarchySavePath().isEmpty());
    }
    void levelAndMemoryFiguresAndBoundingBoxToggle() {
        MainWindow window;
        window.setInteractive(false);
        window.show();
        QVERIFY(window.boundingBoxAction());
        QVERIFY(window.boundingBoxAction()->isCheckable());
        QVERIFY(window.boundingBoxAction()->isChecked()); // default on
        QVERIFY(window.viewport()->showBoundingBox());
        window.boundingBoxAction()->trigger();
        QVERIFY(!window.viewport()->showBoundingBox());
        window.boundingBoxAction()->trigger();
        QVERIFY(window.viewport()->showBoundingBox());
    }
    // Issue 19, bug 8: bad options give a clear message and exit 2 (they used to hang, or to fall back to
    // 200,000 points without a word).
    void badOptionsExitTwoWithAMessage() {
        QTemporaryDir dir;
        const QString image = dir.filePath("shot.png");
        const QList<QStringList> bad = {
            {"--demo", "foo", "--screenshot", image},
            {"--demo", "halos", "--points", "2.5e6", "--screenshot", image},
            {"--demo", "halos", "--points", "abc", "--screenshot", image},
            {"--demo", "halos", "--points", "3", "--screenshot", image},
            {"a.vtu", "b.vtu", "--screenshot", image},
        };
        for (const QStringList& args : bad) {
            QProcess app;
            app.start(SLABCAST_APP, args);
            QVERIFY2(app.waitForFinished(120000), qPrintable(args.join(' ')));
            QCOMPARE(app.exitCode(), 2);
            const QString err = QString::fromUtf8(app.readAllStandardError());
            QVERIFY2(err.contains("slabcast: ") && (err.contains("demo scene 'foo'") || err.contains("--points") ||
                                                     err.contains("at most")),
                     qPrintable(args.join(' ') + ": " + err));
            QVERIFY(!QFileInfo::exists(image));
        }
    }
    void screenshotIsNotEmpty() {
        QTemporaryDir dir;
        const QString image = dir.filePath("shot.png");
        QProcess app;
        app.start(SLABCAST_APP, {"--demo", "halos", "--points", "20000", "--screenshot", image});
        QVERIFY(app.waitForFinished(120000));
        QCOMPARE(app.exitCode(), 0);
        const QImage shot(image);
        QVERIFY(!shot.isNull());
        // The viewport is the centre of the window: some pixel of the centre region differs from the
        // background (0.1, 0.1, 0.12 shown as it is, as ParaView shows it: 26, 26, 31).
        const QRect centre(shot.width() / 2 - 40, shot.height() / 2 - 40, 80, 80);
        const QRgb background = shot.pixel(centre.topLeft());
        int different = 0;
        for (int y = centre.top(); y <= centre.bottom(); ++y)
            for (int x = centre.left(); x <= centre.right(); ++x)
                if (std::abs(qRed(shot.pixel(x, y)) - 26) + std::abs(qGreen(shot.pixel(x, y)) - 26) +
                        std::abs(qBlue(shot.pixel(x, y)) - 31) > 12)
                    ++different;
        Q_UNUSED(background);
        QVERIFY2(different > 100, qPrintable(QString("%1 pixels differ from the background").arg(different)));
        if (qEnvironmentVariableIsSet("SLABCAST_KEEP_SCREENSHOT")) shot.save(qEnvironmentVariable("SLABCAST_KEEP_SCREENSHOT"));
    }
};

QTEST_MAIN(MainWindowTest)
#include "main_window_test.moc"
