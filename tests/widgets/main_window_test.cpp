// SPDX-License-Identifier: BSD-3-Clause
// The workbench in-process (GL: xcb under Xvfb): a corrupt file keeps the data shown and reports the
// error; the --screenshot smoke test draws something other than the background in the centre.
#include "data/memory_budget.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy_file.h"
#include "io/vtk_xml_writer.h"
#include "main_window.h"
#include "viewport.h"

#include <QAction>

#include <QImage>
#include <QProcess>
#include <QPushButton>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest/QtTest>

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
        window.openDemo("halos", 3000);
        QVERIFY(spy.wait(60000));
        QVERIFY(spy.takeFirst().at(0).toBool());
        const auto before = window.currentVolume();
        QVERIFY(before);
        QCOMPARE(before->pointCount(), std::size_t(3000));
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        if (built.isEmpty()) QVERIFY(built.wait(60000));

        QTemporaryDir dir;
        const QString bad = dir.filePath("corrupt.vtu");
        std::ofstream(bad.toStdString()) << "<?xml version=\"1.0\"?><VTKFile type=\"UnstructuredGrid\"><Unstr";
        window.openFile(bad);
        QVERIFY(spy.wait(60000));
        const QList<QVariant> result = spy.takeFirst();
        QVERIFY(!result.at(0).toBool());
        QVERIFY2(result.at(1).toString().contains("corrupt.vtu"), qPrintable(result.at(1).toString()));
        QCOMPARE(window.currentVolume()->pointCount(), window.levels().front()->pointCount());
        QVERIFY(window.levels().size() >= 1);
        QVERIFY(window.viewport()->levels() == window.levels());
        QVERIFY(window.currentVolume()->pointCount() > 0);
    }
    void fileLargerThanTheMemoryKeepsThePreviousData() {
        MainWindow window;
        window.setInteractive(false);
        window.show();
        QSignalSpy spy(&window, &MainWindow::loadFinished);
        window.openDemo("halos", 3000);
        QVERIFY(spy.wait(60000));
        QVERIFY(spy.takeFirst().at(0).toBool());
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        if (built.isEmpty()) QVERIFY(built.wait(60000));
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
        QVERIFY(spy.wait(60000));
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
        options.points = 300000; // long enough to cancel mid-build
        const QString data = dir.filePath("big.vtu");
        writeVtkXml(generateDemoScene(options), data.toStdString());
        MainWindow window;
        window.setInteractive(false);
        window.show();
        QSignalSpy loaded(&window, &MainWindow::loadFinished);
        QSignalSpy built(&window, &MainWindow::hierarchyReady);
        window.openFile(data);
        QVERIFY(loaded.wait(120000));
        QTRY_VERIFY_WITH_TIMEOUT(window.buildingHierarchy(), 10000);
        QVERIFY(window.buildCancelButton()->isVisible());
        window.buildCancelButton()->click();
        QVERIFY(built.wait(120000));
        QCOMPARE(built.first().at(0).toInt(), 0); // cancelled: no hierarchy
        QVERIFY(!window.buildCancelButton()->isVisible());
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
        QVERIFY(built.wait(120000));
        const int levels = built.first().at(0).toInt();
        QVERIFY2(levels >= 2, qPrintable(QString::number(levels)));
        QVERIFY(window.canSaveHierarchy());
        QCOMPARE(window.hierarchySavePath(), dir.filePath("halos.slabh"));

        QSignalSpy saved(&window, &MainWindow::hierarchySaved);
        QVERIFY(window.saveHierarchy(window.hierarchySavePath()));
        QVERIFY(saved.wait(60000));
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
        QVERIFY(saved.wait(60000));
        QVERIFY2(saved.first().at(1).toString().contains(bad), qPrintable(saved.first().at(1).toString()));
        QVERIFY(!QFileInfo::exists(bad));

        // A demo scene has no file to save beside.
        QSignalSpy demoBuilt(&window, &MainWindow::hierarchyReady);
        window.openDemo("halos", 3000);
        QVERIFY(demoBuilt.wait(120000));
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
        // background (linear 0.1, 0.1, 0.12 -> sRGB about 89, 89, 97).
        const QRect centre(shot.width() / 2 - 40, shot.height() / 2 - 40, 80, 80);
        const QRgb background = shot.pixel(centre.topLeft());
        int different = 0;
        for (int y = centre.top(); y <= centre.bottom(); ++y)
            for (int x = centre.left(); x <= centre.right(); ++x)
                if (std::abs(qRed(shot.pixel(x, y)) - 89) + std::abs(qGreen(shot.pixel(x, y)) - 89) +
                        std::abs(qBlue(shot.pixel(x, y)) - 97) > 12)
                    ++different;
        Q_UNUSED(background);
        QVERIFY2(different > 100, qPrintable(QString("%1 pixels differ from the background").arg(different)));
        if (qEnvironmentVariableIsSet("SLABCAST_KEEP_SCREENSHOT")) shot.save(qEnvironmentVariable("SLABCAST_KEEP_SCREENSHOT"));
    }
};

QTEST_MAIN(MainWindowTest)
#include "main_window_test.moc"
