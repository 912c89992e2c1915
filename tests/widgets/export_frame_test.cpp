// SPDX-License-Identifier: BSD-3-Clause
// File > Export Frame: the job writes the demo scene to EXR with the CPU and GL compositors (GL: xcb under
// Xvfb, skipped without a display), tiles equal one band, cancel leaves nothing, and the dialog's request
// follows its widgets.
#include "data/boundary_surface.h"
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "export_frame_dialog.h"
#include "frame_export_job.h"
#include "io/exr_writer.h"
#include "model/session.h"
#include "model/transfer_function_io.h"
#include "render/frame_attributes.h"

#include <QCheckBox>
#include <QComboBox>
#include <QGuiApplication>
#include <QLineEdit>
#include <QPointer>
#include <QProgressDialog>
#include <QPushButton>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QtTest/QtTest>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

using namespace slabcast;

namespace {

std::shared_ptr<const Volume> demoVolume() {
    static const auto volume = [] {
        DemoOptions o;
        o.scene = DemoScene::Halos;
        o.points = 6000;
        o.seed = 11;
        return std::make_shared<const Volume>(generateDemoScene(o));
    }();
    return volume;
}

ExportScene demoScene() {
    const auto volume = demoVolume();
    const Field* density = volume->findField("density");
    const std::size_t field = density ? std::size_t(density - volume->fields.data()) : 0;
    const Session session = defaultSession(*volume, field);
    ExportScene s;
    s.levels = {volume};
    s.field = field;
    s.camera = session.camera;
    s.transferFunction = session.transferFunction;
    s.pipeline.slicing = session.slicing;
    s.pipeline.boundary = session.boundary;
    s.compositor.classification = session.classification;
    s.compositor.background = session.background;
    if (session.occupancy) s.boundary = std::make_shared<const BoundarySurface>(boundaryOf(*volume));
    s.version = "0.1.0-test";
    return s;
}

struct Outcome {
    bool done = false;
    bool ok = false;
    QString message;
    int progressCalls = 0;
    int lastDone = 0, lastTotal = 0;
};

// Runs the job to its end; signals are received queued on this (the GUI) thread, in the order the worker sent
// them: every progress() before finished(). The largest job here takes about 1.5 s in Release: 120 s leaves
// room for the sanitizers on a busy machine.
Outcome runJob(FrameExportJob& job, const ExportScene& scene, const ExportRequest& request, QObject* context) {
    Outcome out;
    auto c1 = QObject::connect(&job, &FrameExportJob::progress, context, [&](int done, int total) {
        ++out.progressCalls;
        out.lastDone = done;
        out.lastTotal = total;
    });
    auto c2 = QObject::connect(&job, &FrameExportJob::finished, context, [&](bool ok, const QString& m, double) {
        out.done = true;
        out.ok = ok;
        out.message = m;
    });
    job.start(scene, request);
    if (!QTest::qWaitFor([&] { return out.done; }, 120000)) out.message = QStringLiteral("timed out");
    job.wait();
    QObject::disconnect(c1);
    QObject::disconnect(c2);
    return out;
}

double meanAlpha(const ImageRgba& image) {
    double sum = 0.0;
    for (const glm::vec4& p : image.pixels())
        sum += p.w;
    return sum / double(image.pixelCount());
}

double meanDifference(const ImageRgba& a, const ImageRgba& b) {
    if (a.width() != b.width() || a.height() != b.height()) return 1e30;
    double sum = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c)
            sum += std::abs(a.pixels()[i][c] - b.pixels()[i][c]);
    return sum / (4.0 * double(a.pixelCount()));
}

double maxDifference(const ImageRgba& a, const ImageRgba& b) {
    if (a.width() != b.width() || a.height() != b.height()) return 1e30;
    double m = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c)
            m = std::max(m, double(std::abs(a.pixels()[i][c] - b.pixels()[i][c])));
    return m;
}

std::map<std::string, std::string> attributes(const std::filesystem::path& path) {
    std::map<std::string, std::string> out;
    for (const auto& [k, v] : readExrInfo(path).attributes)
        out[k] = v;
    return out;
}

bool hasDisplay() {
    const QString platform = QGuiApplication::platformName();
    return platform == QLatin1String("xcb") || platform == QLatin1String("wayland");
}

std::size_t filesIn(const QString& dir) {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.toStdString()))
        ++n;
    return n;
}

} // namespace

class ExportFrameTest : public QObject {
    Q_OBJECT
  private:
    // Exports the demo scene at 300 x 200 with `compositor`, checks the file and returns its image.
    ImageRgba exportDemo(ExportCompositor compositor, const QString& file, const QString& expectedCompositor) {
        const ExportScene scene = demoScene();
        ExportRequest r;
        r.path = file.toStdString();
        r.width = 300;
        r.height = 200;
        r.pixelType = ExrPixelType::Float;
        r.compression = ExrCompression::Zip;
        r.compositor = compositor;
        FrameExportJob job;
        const Outcome out = runJob(job, scene, r, this);
        [&] {
            QVERIFY2(out.ok, qPrintable(out.message));
            QVERIFY2(!out.message.contains("not available"), qPrintable(out.message)); // no CPU fallback
            QVERIFY(!job.isRunning());
            QCOMPARE(out.lastDone, out.lastTotal);
            QCOMPARE(out.progressCalls, out.lastTotal);
            QVERIFY(std::filesystem::exists(r.path));
            const ExrInfo info = readExrInfo(r.path);
            QCOMPARE(info.width, 300);
            QCOMPARE(info.height, 200);
            QCOMPARE(info.pixelType, ExrPixelType::Float);
            auto a = attributes(r.path);
            QCOMPARE(a.size(), std::size_t(13));
            QVERIFY2(a["slabcast.occupancy"].starts_with("the convex hull of the points, "),
                     a["slabcast.occupancy"].c_str());
            QCOMPARE(a["slabcast.version"], std::string("0.1.0-test"));
            QCOMPARE(a["slabcast.camera"], exrCameraText(scene.camera));
            QCOMPARE(a["slabcast.transferFunction"], scene.transferFunction.name);
            QCOMPARE(a["slabcast.transferFunctionHash"], transferFunctionHash(scene.transferFunction));
            QCOMPARE(a["slabcast.data"], demoVolume()->sourcePath);
            QCOMPARE(a["slabcast.field"], demoVolume()->fields[scene.field].name);
            QCOMPARE(a["slabcast.level"], std::string("0"));
            QVERIFY2(QString::fromStdString(a["slabcast.compositor"]).startsWith(expectedCompositor),
                     a["slabcast.compositor"].c_str());
            QCOMPARE(a["slabcast.colorEncoding"], std::string(kExrColorEncoding)); // display values, not linear
            // Issue 19: the clip box, the colour map's range and scale, as slabcast-cli render writes them.
            QCOMPARE(a["slabcast.clipBox"], exrClipBoxText(scene.pipeline.clipBox));
            QCOMPARE(a["slabcast.colorMapScale"],
                     std::string(scene.transferFunction.scale == ScalarScale::Log ? "log" : "linear"));
            QVERIFY(!a["slabcast.colorMapRange"].empty());
        }();
        const ImageRgba image = readExr(r.path);
        return image;
    }

  private Q_SLOTS:
    void exportsDemoSceneWithCpu() {
        QTemporaryDir dir;
        const ImageRgba image = exportDemo(ExportCompositor::Cpu, dir.filePath("cpu.exr"), "cpu");
        QCOMPARE(image.width(), 300);
        QVERIFY2(meanAlpha(image) > 0.01, "the frame must show the data");
    }

    void exportsDemoSceneWithGlOnTheWorkerThread() {
        if (!hasDisplay()) QSKIP("no display (run under xvfb-run with QT_QPA_PLATFORM=xcb)");
        QTemporaryDir dir;
        const ImageRgba gl = exportDemo(ExportCompositor::Gl, dir.filePath("gl.exr"), "gl");
        if (QTest::currentTestFailed()) return;
        QVERIFY2(meanAlpha(gl) > 0.01, "the frame must show the data");
        const ImageRgba cpu = exportDemo(ExportCompositor::Cpu, dir.filePath("cpu.exr"), "cpu");
        const double mean = meanDifference(gl, cpu);
        qInfo("GL vs CPU: mean difference %g, max %g", mean, maxDifference(gl, cpu));
        QVERIFY2(mean < 1e-4, "the GL and CPU compositors draw the same frame");
    }

    void tiledExportEqualsSingleBand() {
        QTemporaryDir dir;
        const ExportScene scene = demoScene();
        ExportRequest r;
        r.width = 2000;
        r.height = 1500;
        r.pixelType = ExrPixelType::Float;
        r.compression = ExrCompression::Zips;
        r.path = dir.filePath("whole.exr").toStdString();
        FrameExportJob job;
        const Outcome whole = runJob(job, scene, r, this);
        QVERIFY2(whole.ok, qPrintable(whole.message));
        QCOMPARE(whole.lastTotal, 1); // 2000 x 1500 floats (46 MiB) fit the default 256 MiB band

        ExportRequest t = r;
        t.path = dir.filePath("tiled.exr").toStdString();
        t.tiling.bandBytes = std::size_t(2000) * 16 * 300; // bands of 300 rows
        t.tiling.maxTileSide = 700;                       // 3 columns
        t.tiledFile = true;
        const Outcome tiled = runJob(job, scene, t, this); // the same job object, run twice
        QVERIFY2(tiled.ok, qPrintable(tiled.message));
        QCOMPARE(tiled.lastTotal, 5 * 3);
        QCOMPARE(tiled.progressCalls, 15);
        QVERIFY(readExrInfo(t.path).tiled);

        const ImageRgba a = readExr(r.path), b = readExr(t.path);
        QCOMPARE(b.width(), 2000);
        QCOMPARE(b.height(), 1500);
        QVERIFY2(meanAlpha(a) > 0.01, "the frame must show the data");
        // Rounding of the region transform may move a pixel centre lying on an edge to the other triangle.
        QVERIFY2(meanDifference(a, b) < 1e-6, "tiles equal one band");
        QVERIFY2(maxDifference(a, b) < 0.05, "tiles equal one band");
    }

    void cancelLeavesNoFile() {
        QTemporaryDir dir;
        ExportScene scene = demoScene();
        ExportRequest r;
        r.width = 640;
        r.height = 480;
        r.tiling.maxTileSide = 64; // 10 x 8 tiles
        r.path = dir.filePath("cancelled.exr").toStdString();
        FrameExportJob job;
        // Directly on the worker thread after the first tile: the export stops before its second.
        int seen = 0;
        connect(&job, &FrameExportJob::progress, &job, [&](int, int) { ++seen; job.cancel(); },
                Qt::DirectConnection);
        const Outcome out = runJob(job, scene, r, this);
        QVERIFY(!out.ok);
        QCOMPARE(out.message, QStringLiteral("cancelled"));
        QCOMPARE(seen, 1);
        QVERIFY(!std::filesystem::exists(r.path));
        QCOMPARE(filesIn(dir.path()), std::size_t(0)); // no temporary file either
    }

    void cancelKeepsAPreviousFile() {
        QTemporaryDir dir;
        const std::filesystem::path path = dir.filePath("kept.exr").toStdString();
        { std::ofstream(path) << "previous"; }
        ExportRequest r;
        r.width = 200;
        r.height = 200;
        r.tiling.maxTileSide = 50;
        r.path = path;
        FrameExportJob job;
        connect(&job, &FrameExportJob::progress, &job, [&](int, int) { job.cancel(); }, Qt::DirectConnection);
        const Outcome out = runJob(job, demoScene(), r, this);
        QCOMPARE(out.message, QStringLiteral("cancelled"));
        QCOMPARE(std::filesystem::file_size(path), std::uintmax_t(8));
        QCOMPARE(filesIn(dir.path()), std::size_t(1));
    }

    void progressDialogFollowsTheJobAndClosesItself() {
        QTemporaryDir dir;
        ExportRequest r;
        r.width = 120;
        r.height = 80;
        r.tiling.maxTileSide = 40; // 3 x 2 tiles
        r.path = dir.filePath("p.exr").toStdString();
        FrameExportJob job;
        QPointer<QProgressDialog> dialog = makeExportProgressDialog(job, nullptr);
        int maximum = 0, value = 0;
        connect(&job, &FrameExportJob::progress, this, [&](int, int) {
            if (dialog) maximum = dialog->maximum(), value = dialog->value();
        });
        const Outcome out = runJob(job, demoScene(), r, this);
        QVERIFY2(out.ok, qPrintable(out.message));
        QCOMPARE(maximum, 1000); // per mille of the frame
        QCOMPARE(value, 1000);
        QTRY_VERIFY_WITH_TIMEOUT(dialog.isNull(), 120000); // deleted after finished(), at a later event-loop turn
    }

    // Issue 19, bug 12: a frame of one tile moves the bar while it is drawn, not only when it is done.
    void oneTileReportsItsProgressWithinTheTile() {
        QTemporaryDir dir;
        ExportRequest r;
        r.width = 200;
        r.height = 150; // one tile
        r.path = dir.filePath("one.exr").toStdString();
        FrameExportJob job;
        QPointer<QProgressDialog> dialog = makeExportProgressDialog(job, nullptr);
        std::vector<double> fractions;
        std::vector<int> values;
        connect(&job, &FrameExportJob::tileProgress, this, [&](int done, int total, double fraction) {
            QCOMPARE(done, 0);
            QCOMPARE(total, 1);
            fractions.push_back(fraction);
            if (dialog) values.push_back(dialog->value());
        });
        const Outcome out = runJob(job, demoScene(), r, this);
        QVERIFY2(out.ok, qPrintable(out.message));
        QCOMPARE(out.progressCalls, 1);
        QVERIFY(fractions.size() >= 3);
        QCOMPARE(fractions.back(), 1.0);
        for (std::size_t i = 1; i < fractions.size(); ++i) QVERIFY(fractions[i] >= fractions[i - 1]);
        QVERIFY(std::any_of(fractions.begin(), fractions.end(), [](double f) { return f > 0.0 && f < 1.0; }));
        // The dialog's bar (per mille) followed them before the tile was done.
        QVERIFY(std::any_of(values.begin(), values.end(), [](int v) { return v > 0 && v < 1000; }));
        QTRY_VERIFY_WITH_TIMEOUT(dialog.isNull(), 120000);
    }

    void unwritableFolderReportsTheError() {
        ExportRequest r;
        r.width = 40;
        r.height = 30;
        r.path = "/nonexistent-folder-of-slabcast/frame.exr";
        FrameExportJob job;
        const Outcome out = runJob(job, demoScene(), r, this);
        QVERIFY(!out.ok);
        QVERIFY2(out.message.contains("nonexistent-folder-of-slabcast"), qPrintable(out.message));
    }

    void startRejectsBadRequests() {
        FrameExportJob job;
        ExportRequest r;
        r.path = "x.exr";
        ExportScene none;
        QVERIFY_THROWS_EXCEPTION(RangeError, job.start(none, r)); // degenerate: no levels
        ExportRequest level = r;
        level.level = 1;
        QVERIFY_THROWS_EXCEPTION(RangeError, job.start(demoScene(), level));
        ExportRequest size = r;
        size.width = 0;
        QVERIFY_THROWS_EXCEPTION(RangeError, job.start(demoScene(), size));
        size.width = 65537;
        QVERIFY_THROWS_EXCEPTION(RangeError, job.start(demoScene(), size));
        ExportRequest path = r;
        path.path.clear();
        QVERIFY_THROWS_EXCEPTION(RangeError, job.start(demoScene(), path));
        ExportScene field = demoScene();
        field.field = 99;
        QVERIFY_THROWS_EXCEPTION(RangeError, job.start(field, r));
        QVERIFY(!job.isRunning());
        QVERIFY_THROWS_EXCEPTION(RangeError, exrFrameAttributes(Camera{}, TransferFunction{}, *demoVolume(), 99, 0,
                                                                std::nullopt, "cpu", "0"));
    }

    void dialogRequestReflectsItsWidgets() {
        ExportFrameDialog dialog;
        QCOMPARE(dialog.widthSpinBox()->maximum(), 65536);
        QCOMPARE(dialog.heightSpinBox()->maximum(), 65536);
        QCOMPARE(dialog.compressionComboBox()->count(), 10); // every ExrCompression
        QVERIFY(!dialog.okButton()->isEnabled());             // no path yet
        dialog.setLevels({1000000, 250000, 60000});
        QCOMPARE(dialog.levelComboBox()->count(), 3);
        QCOMPARE(dialog.request().level, 0); // default: the finest

        dialog.widthSpinBox()->setValue(4000);
        dialog.heightSpinBox()->setValue(3000);
        dialog.lockAspectCheckBox()->setChecked(true);
        dialog.widthSpinBox()->setValue(32768);
        QCOMPARE(dialog.heightSpinBox()->value(), 24576);
        dialog.heightSpinBox()->setValue(300);
        QCOMPARE(dialog.widthSpinBox()->value(), 400);
        dialog.lockAspectCheckBox()->setChecked(false);
        dialog.heightSpinBox()->setValue(1000);
        QCOMPARE(dialog.widthSpinBox()->value(), 400);

        dialog.pixelTypeComboBox()->setCurrentIndex(dialog.pixelTypeComboBox()->findData(int(ExrPixelType::Float)));
        dialog.compressionComboBox()->setCurrentIndex(
            dialog.compressionComboBox()->findData(int(ExrCompression::Piz)));
        dialog.tiledFileCheckBox()->setChecked(true);
        dialog.levelComboBox()->setCurrentIndex(2);
        dialog.compositorComboBox()->setCurrentIndex(
            dialog.compositorComboBox()->findData(int(ExportCompositor::Gl)));
        dialog.pathLineEdit()->setText("/tmp/frame");
        QVERIFY(dialog.okButton()->isEnabled());

        const ExportRequest r = dialog.request();
        QCOMPARE(r.width, 400);
        QCOMPARE(r.height, 1000);
        QCOMPARE(r.pixelType, ExrPixelType::Float);
        QCOMPARE(r.compression, ExrCompression::Piz);
        QVERIFY(r.tiledFile);
        QCOMPARE(r.level, 2);
        QCOMPARE(r.compositor, ExportCompositor::Gl);
        QCOMPARE(r.path, std::filesystem::path("/tmp/frame.exr")); // the extension added
        const ExrWriteOptions o = r.exrOptions();
        QCOMPARE(o.compression, ExrCompression::Piz);
        QVERIFY(o.tiled);

        // setRequest round-trips, the tiling included.
        ExportRequest back;
        back.width = 65536;
        back.height = 1;
        back.compression = ExrCompression::Dwab;
        back.level = 1;
        back.path = "/tmp/a.exr";
        back.tiling.maxTileSide = 123;
        dialog.setRequest(back);
        const ExportRequest again = dialog.request();
        QCOMPARE(again.width, 65536);
        QCOMPARE(again.height, 1);
        QCOMPARE(again.compression, ExrCompression::Dwab);
        QCOMPARE(again.level, 1);
        QCOMPARE(again.compositor, ExportCompositor::Cpu);
        QVERIFY(!again.tiledFile);
        QCOMPARE(again.tiling.maxTileSide, 123);
        back.level = 3;
        QVERIFY_THROWS_EXCEPTION(RangeError, dialog.setRequest(back));
        QVERIFY_THROWS_EXCEPTION(RangeError, dialog.setLevels({10, 5}, 2));
    }
};

int main(int argc, char** argv) {
    // Without a display the widgets still run (offscreen); the GL export is skipped.
    if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY") &&
        qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    QApplication app(argc, argv);
    ExportFrameTest test;
    return QTest::qExec(&test, argc, argv);
}

#include "export_frame_test.moc"
