// SPDX-License-Identifier: BSD-3-Clause
// The docks drive their models: set a control, check what they emit. Offscreen platform, no GL.
#include "clip_box_dock.h"
#include "data/error.h"
#include "data/volume.h"
#include "data/volume_summary.h"
#include "level_dock.h"
#include "stats_dock.h"
#include "tf_curve_scene.h"
#include "transfer_function_dock.h"
#include "value_axis.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QKeyEvent>
#include <QPushButton>
#include <QGraphicsView>
#include <QHeaderView>
#include <QSignalSpy>
#include <QSlider>
#include <QSpinBox>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest/QtTest>

#include <cmath>
#include <random>

using namespace slabcast;

namespace {
std::shared_ptr<const Volume> makeVolume() {
    // 64 points of a seeded generator on [0, 2] x [0, 4] x [0, 8], two fields.
    std::mt19937 rng(7);
    auto unit = [&] { return double(rng()) / 4294967296.0; };
    std::vector<glm::dvec3> p;
    std::vector<float> a, b;
    for (int i = 0; i < 64; ++i) {
        p.push_back({2 * unit(), 4 * unit(), 8 * unit()});
        a.push_back(float(10.0 + 90.0 * unit()));
        b.push_back(float(-1.0 + 2.0 * unit()));
    }
    p.push_back({0, 0, 0});
    p.push_back({2, 4, 8});
    a.push_back(10.f), a.push_back(100.f), b.push_back(-1.f), b.push_back(1.f);
    auto v = std::make_shared<Volume>();
    v->setPositions(p);
    v->addField("a", a);
    v->addField("b", b);
    v->finalize();
    return v;
}
} // namespace

class DockTest : public QObject {
    Q_OBJECT
  private Q_SLOTS:
    void autoPicksCoarserLevelWhenBudgetShrinks() {
        const std::vector<std::size_t> points = {1000000, 250000, 60000, 15000};
        const std::vector<double> times = {0.200, 0.050, 0.012, 0.003};
        QCOMPARE(chooseAutoLevel(times, points, 1.0), 0);
        QCOMPARE(chooseAutoLevel(times, points, 0.060), 1);
        QCOMPARE(chooseAutoLevel(times, points, 0.033), 2);
        QCOMPARE(chooseAutoLevel(times, points, 0.001), 3); // nothing fits: the coarsest
    }
    void autoEstimatesUnknownTimesFromPoints() {
        const double nan = std::nan("");
        const std::vector<std::size_t> points = {1000000, 100000, 10000};
        // Only the coarsest measured (1 ms for 10,000 points): level 1 estimated at 10 ms, level 0 at 100 ms.
        QCOMPARE(chooseAutoLevel({nan, nan, 0.001}, points, 0.033), 1);
        QCOMPARE(chooseAutoLevel({nan, nan, nan}, points, 0.033), 2); // nothing known: the coarsest
        QCOMPARE(chooseAutoLevel({}, {}, 0.033), -1);                 // degenerate: no levels
        QVERIFY_THROWS_EXCEPTION(std::exception, chooseAutoLevel({0.1}, points, 0.033));
    }
    void levelDockControls() {
        LevelDock dock;
        dock.setLevels({1000, 100, 10}, 1);
        QCOMPARE(dock.table()->rowCount(), 4);
        QVERIFY(dock.autoLevel());
        QCOMPARE(dock.budgetSeconds(), 0.033);
        QSignalSpy spy(&dock, &LevelDock::levelChoiceChanged);
        dock.budgetSpinBox()->setValue(100);
        QCOMPARE(dock.budgetSeconds(), 0.1);
        dock.setFixedLevel(2);
        QVERIFY(!dock.autoLevel());
        QCOMPARE(dock.fixedLevel(), 2);
        QVERIFY(spy.count() >= 2);
        dock.setFrameTime(1, 0.0125);
        QCOMPARE(dock.table()->item(2, 2)->text(), QString("12.5 ms"));
        QTest::mouseClick(dock.autoCheckBox(), Qt::LeftButton);
        QVERIFY(dock.autoLevel());
        QVERIFY(dock.table()->selectedItems().isEmpty()); // Auto: no row stays highlighted
    }
    // Issue 19, bug 11: numbers in the locale (German: 1.234.567 Punkte, 12,5 ms, 1,2 MiB), every column of
    // the level table as wide as its contents.
    void levelDockNumbersFollowTheLocale() {
        const QLocale before;
        QLocale::setDefault(QLocale(QLocale::German, QLocale::Germany));
        {
            LevelDock dock;
            dock.setLevels({1234567, 100}, {1258291, 2048});
            dock.setFrameTime(0, 0.0125);
            QCOMPARE(dock.table()->item(0, 1)->text(), QString("1.234.567"));
            QCOMPARE(dock.table()->item(0, 2)->text(), QString("12,5 ms"));
            QCOMPARE(dock.table()->item(0, 3)->text(), QString("1,2 MiB"));
            dock.resize(250, 400);
            dock.show();
            QVERIFY(QTest::qWaitForWindowExposed(&dock));
            const QHeaderView* header = dock.table()->horizontalHeader();
            for (int c = 0; c + 1 < dock.table()->columnCount(); ++c) {
                const QString text = dock.table()->item(0, c)->text();
                QVERIFY2(header->sectionSize(c) >= dock.table()->fontMetrics().horizontalAdvance(text), qPrintable(text));
            }
        }
        QLocale::setDefault(before);
    }
    // Issue 19, bug 6: a fixed level asked for before its level exists (a session opened while its hierarchy
    // builds) is taken when the level arrives, and the table shows the choice.
    void levelDockKeepsAFixedLevelUntilItArrives() {
        LevelDock dock;
        dock.setLevels({1000}, 1); // the data alone, the hierarchy building
        QSignalSpy spy(&dock, &LevelDock::levelChoiceChanged);
        dock.setFixedLevel(2);
        QVERIFY(!dock.autoLevel());
        QCOMPARE(dock.fixedLevel(), 0); // the only level there is, meanwhile
        const int before = spy.count();
        dock.setLevels({1000, 100, 10});
        QCOMPARE(dock.fixedLevel(), 2);
        QVERIFY(spy.count() > before); // the viewport hears of it
        QCOMPARE(dock.table()->selectedItems().size(), dock.table()->columnCount());
        QCOMPARE(dock.table()->selectedItems().first()->row(), 2);
        dock.setAutoLevel(true);
        QVERIFY(dock.table()->selectedItems().isEmpty());
        dock.setAutoLevel(false);
        QCOMPARE(dock.table()->selectedItems().first()->row(), 2);
    }
    void levelDockMemoryAndRefinementCap() {
        LevelDock dock;
        QCOMPARE(dock.table()->columnCount(), 4);
        QCOMPARE(dock.table()->horizontalHeaderItem(3)->text(), QString("Memory"));
        dock.setLevels({1000, 100}, {3u << 20, 1536}, 1);
        QCOMPARE(dock.table()->rowCount(), 3);
        QCOMPARE(dock.table()->item(0, 3)->text(), QString()); // the loading row
        QCOMPARE(dock.table()->item(1, 3)->text(), QString::fromStdString(humanBytes(3u << 20)));
        QCOMPARE(dock.table()->item(2, 3)->text(), QString::fromStdString(humanBytes(1536)));
        QCOMPARE(dock.memoryBytes().size(), std::size_t(2));
        dock.setLevels({1000, 100}); // degenerate: no memory known
        QCOMPARE(dock.table()->item(0, 3)->text(), QString());
        QVERIFY_THROWS_EXCEPTION(RangeError, dock.setLevels({1000, 100}, {5}, 0));

        QCOMPARE(dock.refineCap(), 0); // default: the finest
        QCOMPARE(dock.refineCapSpinBox()->text(), dock.refineCapSpinBox()->specialValueText());
        QSignalSpy spy(&dock, &LevelDock::levelChoiceChanged);
        dock.refineCapSpinBox()->setValue(2);
        QCOMPARE(dock.refineCap(), 2);
        QCOMPARE(spy.count(), 1);
        dock.setRefineCap(1000); // clamped by the spin box
        QCOMPARE(dock.refineCap(), dock.refineCapSpinBox()->maximum());
        dock.setRefineCap(-3);
        QCOMPARE(dock.refineCap(), 0);

        QVERIFY(dock.reducedResolution()); // on by default
        QSignalSpy reduce(&dock, &LevelDock::reducedResolutionChanged);
        dock.reducedResolutionCheckBox()->click(); // as the user does
        QVERIFY(!dock.reducedResolution());
        QCOMPARE(reduce.count(), 1);
        QCOMPARE(reduce.first().first().toBool(), false);
        dock.setReducedResolution(true);
        QCOMPARE(reduce.count(), 2);
    }
    void clipBoxDockEmitsTheBox() {
        ClipBoxDock dock;
        const auto v = makeVolume();
        dock.setDataBounds(v->bounds());
        QVERIFY(!dock.clipBox());
        QSignalSpy spy(&dock, &ClipBoxDock::clipBoxChanged);
        dock.enableCheckBox()->setChecked(true);
        QCOMPARE(spy.count(), 1);
        auto box = spy.takeFirst().at(0).value<std::optional<Bounds>>();
        QVERIFY(box);
        QCOMPARE(box->max.z, 8.0);
        dock.boundSpinBox(2)->setValue(3.0); // min z
        box = spy.takeLast().at(0).value<std::optional<Bounds>>();
        QCOMPARE(box->min.z, 3.0);
        dock.boundSpinBox(5)->setValue(1.0); // max z below min z drags min along
        box = dock.clipBox();
        QCOMPARE(box->max.z, 1.0);
        QCOMPARE(box->min.z, 1.0);
        dock.boundSpinBox(0)->setValue(-5.0); // outside the data: clamped by the spin box range
        QCOMPARE(dock.clipBox()->min.x, 0.0);
        dock.resetButton()->click();
        QCOMPARE(dock.clipBox()->min.z, 0.0);
        // The sliders follow the spin boxes and drive them.
        QCOMPARE(dock.boundSlider(5)->value(), ClipBoxDock::kSliderSteps);
        dock.boundSlider(5)->setValue(ClipBoxDock::kSliderSteps / 2); // max z to the middle of 0..8
        QCOMPARE(dock.clipBox()->max.z, 4.0);
        dock.boundSpinBox(2)->setValue(2.0);
        QCOMPARE(dock.boundSlider(2)->value(), ClipBoxDock::kSliderSteps / 4);
        dock.enableCheckBox()->setChecked(false);
        QVERIFY(!spy.takeLast().at(0).value<std::optional<Bounds>>());
        // Issue 19, bug 2: the data's own bounds are kept exactly (the spin boxes show them rounded), so that
        // clipping to them drops no point; a session's box too. Bug 3: other data unticks the box.
        Bounds odd;
        odd.min = {-0.123456789, 1.0 / 3.0, 2.0};
        odd.max = {14.3622123, 7.77777777, 1e6 + 0.123};
        dock.setDataBounds(odd);
        QVERIFY(!dock.clipBox());
        dock.enableCheckBox()->setChecked(true);
        QCOMPARE(dock.clipBox()->min, odd.min);
        QCOMPARE(dock.clipBox()->max, odd.max);
        Bounds inner;
        inner.min = {0.100000001, 1.0 / 3.0 + 1e-9, 2.5};
        inner.max = {14.3622, 7.0000001, 1e6};
        dock.setClipBox(inner);
        QCOMPARE(dock.clipBox()->min, inner.min);
        QCOMPARE(dock.clipBox()->max, inner.max);
        dock.setDataBounds(v->bounds());
        QVERIFY(!dock.enableCheckBox()->isChecked());
        QVERIFY(!dock.clipBox());
    }
    void statsDockShowsTheFrame() {
        StatsDock dock;
        FrameStats s;
        s.points = 12345;
        s.slabs = 10;
        s.deliveredSlabs = 8;
        s.triangles = 999;
        s.culledTriangles = 5;
        s.meshSeconds = 0.004;
        dock.addFrame(2, s, 0.020);
        QCOMPARE(dock.valueText("level"), QString("2"));
        QCOMPARE(dock.valueText("culled"), QString("5"));
        QCOMPARE(dock.valueText("mesh"), QString("4.0 ms"));
        QCOMPARE(dock.valueText("fps"), QString("50.0"));
        for (int i = 0; i < 200; ++i) dock.addFrame(0, s, 0.001 * i);
        QCOMPARE(dock.frameTimes().size(), StatsDock::kHistory);
        QCOMPARE(dock.frameTimes().back(), 0.199);
        QCOMPARE(dock.valueText("memory"), QString("-")); // degenerate: no data yet
        dock.setMemoryBytes(5u << 20);
        QCOMPARE(dock.valueText("memory"), QString("5.0 MiB"));
        dock.setMemoryBytes(0);
        QCOMPARE(dock.valueText("memory"), QString("0 bytes"));
    }
    // Issue 19, bug 11: the curve editor fills the dock again after the dock is resized.
    void tfEditorRefitsWhenTheDockIsResized() {
        TransferFunctionDock dock;
        dock.resize(300, 600);
        dock.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dock));
        QGraphicsView* view = dock.curveView();
        const auto fills = [view] {
            // The scene rectangle mapped to the view spans its viewport (within a pixel or two).
            const QRect mapped = view->mapFromScene(view->sceneRect()).boundingRect();
            const QRect port = view->viewport()->rect();
            return std::abs(mapped.width() - port.width()) <= 3 && std::abs(mapped.height() - port.height()) <= 3;
        };
        QTRY_VERIFY(fills());
        const int narrow = view->viewport()->width();
        dock.resize(700, 600);
        QTRY_VERIFY(view->viewport()->width() > narrow + 200);
        QTRY_VERIFY(fills());
        dock.resize(300, 600); // and back
        QTRY_COMPARE(view->viewport()->width(), narrow);
        QTRY_VERIFY(fills());
    }
    // Issue 19, missing 2: value ticks under the curve, and the selected point read and typed in data units.
    void tfEditorAxisAndSelectedPoint() {
        TransferFunctionDock dock;
        QSignalSpy spy(&dock, &TransferFunctionDock::transferFunctionChanged);
        dock.setVolume(makeVolume()); // field a: 10 .. 100, linear
        dock.resize(400, 700);
        dock.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dock));
        QTRY_VERIFY(!dock.valueAxis()->labels().isEmpty());
        QVERIFY2(dock.valueAxis()->labels().contains("40") && dock.valueAxis()->labels().contains("80"),
                 qPrintable(dock.valueAxis()->labels().join(",")));
        QVERIFY(!dock.pointValueSpinBox()->isEnabled()); // nothing selected
        dock.scene()->selectOpacityPoint(1); // the ramp's top end: value 100, opacity 1
        QVERIFY(dock.pointValueSpinBox()->isEnabled());
        QCOMPARE(dock.pointValueSpinBox()->value(), 100.0);
        QCOMPARE(dock.pointOpacitySpinBox()->value(), 1.0);
        spy.clear();
        dock.pointOpacitySpinBox()->setValue(0.5);
        QCOMPARE(spy.size(), 1);
        TransferFunction tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.opacities.back().opacity, 0.5);
        dock.pointValueSpinBox()->setValue(55.0); // t = 0.5 of 10 .. 100
        tf = spy.takeLast().at(0).value<TransferFunction>();
        QVERIFY(std::abs(tf.opacities.back().t - 0.5) < 1e-9);
        QCOMPARE(dock.scene()->selectedOpacityPoint(), 1);
        // On a log scale the box reads and takes values on that scale.
        dock.scaleComboBox()->setCurrentIndex(1);
        dock.scene()->selectOpacityPoint(0);
        QCOMPARE(dock.pointValueSpinBox()->value(), 10.0);
        QTRY_VERIFY(dock.valueAxis()->ticks().scientific);
    }
    void tfDockRangeScaleAndUnit() {
        TransferFunctionDock dock;
        QSignalSpy spy(&dock, &TransferFunctionDock::transferFunctionChanged);
        dock.setVolume(makeVolume());
        QCOMPARE(spy.count(), 1);
        TransferFunction tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.rangeMin, 10.0);
        QCOMPARE(tf.rangeMax, 100.0);
        dock.rangeMaxSpinBox()->setValue(50.0);
        QCOMPARE(spy.takeLast().at(0).value<TransferFunction>().rangeMax, 50.0);
        dock.resetRangeButton()->click();
        QCOMPARE(spy.takeLast().at(0).value<TransferFunction>().rangeMax, 100.0);
        dock.unitDistanceSpinBox()->setValue(2.5);
        QCOMPARE(spy.takeLast().at(0).value<TransferFunction>().unitDistance, 2.5);
        dock.scaleComboBox()->setCurrentIndex(1);
        tf = spy.takeLast().at(0).value<TransferFunction>();
        QVERIFY(tf.scale == ScalarScale::Log);
        // Field b has negative values: a log scale takes its smallest positive value as the minimum.
        QSignalSpy fieldSpy(&dock, &TransferFunctionDock::fieldChanged);
        dock.fieldComboBox()->setCurrentIndex(1);
        QCOMPARE(fieldSpy.takeLast().at(0).toInt(), 1);
        tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.rangeMax, 1.0);
        dock.scaleComboBox()->setCurrentIndex(1);
        tf = spy.takeLast().at(0).value<TransferFunction>();
        QVERIFY(tf.rangeMin > 0.0);
        tf.validate();
    }
    // Issue 20, defects 1 and 2: the first field that varies is selected, the note names the scale the default
    // chose (linear for a signed field) or warns that the field is constant.
    void tfDockIssue20DefaultFieldAndScaleNote() {
        TransferFunctionDock dock;
        auto v = std::make_shared<Volume>();
        v->setPositions(std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
        v->addField("flat", {2, 2, 2, 2});
        v->addField("p", {-1, 1e-3f, 1, 10});
        v->addField("rho", {0, 1e-3f, 1, 10});
        v->finalize();
        QSignalSpy fieldSpy(&dock, &TransferFunctionDock::fieldChanged);
        dock.setVolume(v);
        QCOMPARE(dock.currentField(), 1);
        QCOMPARE(fieldSpy.takeLast().at(0).toInt(), 1);
        QCOMPARE(dock.fieldComboBox()->currentIndex(), 1);
        QCOMPARE(dock.transferFunction().scale, ScalarScale::Linear);
        QVERIFY2(dock.fieldNote().contains("linear (values -1 .. 10, negatives included)"), qPrintable(dock.fieldNote()));
        QVERIFY(!dock.currentFieldIsConstant());
        dock.setCurrentField(2);
        QCOMPARE(dock.transferFunction().scale, ScalarScale::Log);
        QVERIFY2(dock.fieldNote().startsWith("Default scale: log"), qPrintable(dock.fieldNote()));
        dock.setCurrentField(0);
        QVERIFY(dock.currentFieldIsConstant());
        QVERIFY2(dock.fieldNote().contains("flat is constant (2 everywhere)"), qPrintable(dock.fieldNote()));
    }

    void tfDockPresetsAndImportErrors() {
        TransferFunctionDock dock;
        dock.setVolume(makeVolume());
        QSignalSpy spy(&dock, &TransferFunctionDock::transferFunctionChanged);
        dock.applyPreset(1); // greyscale
        const TransferFunction tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.colors.size(), std::size_t(2));
        QCOMPARE(tf.colors.front().rgb.x, 0.0);
        QCOMPARE(tf.opacities.size(), std::size_t(2)); // opacity kept
        const QString error = dock.importParaViewPreset("/nonexistent/preset.json");
        QVERIFY2(error.contains("preset.json"), qPrintable(error));
        QCOMPARE(spy.count(), 0); // nothing changed
    }
    void tfDockImportsVisItColorTable() {
        TransferFunctionDock dock;
        dock.setVolume(makeVolume());
        const TransferFunction before = dock.transferFunction();
        QTemporaryDir dir;
        const QString path = dir.filePath("fire.ct");
        QFile file(path);
        QVERIFY(file.open(QIODevice::WriteOnly));
        file.write("<?xml version=\"1.0\"?>\n<Object name=\"ColorTable\">\n<Object name=\"ColorControlPointList\">\n"
                   "<Object name=\"ColorControlPoint\"><Field name=\"colors\" type=\"unsignedCharArray\" length=\"4\">"
                   "0 0 0 255</Field><Field name=\"position\" type=\"float\">0</Field></Object>\n"
                   "<Object name=\"ColorControlPoint\"><Field name=\"colors\" type=\"unsignedCharArray\" length=\"4\">"
                   "255 51 0 255</Field><Field name=\"position\" type=\"float\">0.6</Field></Object>\n"
                   "<Object name=\"ColorControlPoint\"><Field name=\"colors\" type=\"unsignedCharArray\" length=\"4\">"
                   "255 255 255 255</Field><Field name=\"position\" type=\"float\">1</Field></Object>\n"
                   "</Object>\n</Object>\n");
        file.close();
        QSignalSpy spy(&dock, &TransferFunctionDock::transferFunctionChanged);
        QCOMPARE(dock.importVisItColorTable(path), QString());
        QCOMPARE(spy.count(), 1);
        const TransferFunction tf = dock.transferFunction();
        QCOMPARE(tf.colors.size(), std::size_t(3));
        QCOMPARE(tf.colors[1].t, 0.6);
        QCOMPARE(tf.colors[1].rgb.y, 0.2);
        QCOMPARE(tf.opacities.size(), before.opacities.size()); // opacity, range kept
        QCOMPARE(tf.rangeMin, before.rangeMin);
        QCOMPARE(tf.name, std::string("fire"));
        // A broken table changes nothing and names the file.
        QFile bad(dir.filePath("bad.ct"));
        QVERIFY(bad.open(QIODevice::WriteOnly));
        bad.write("<Object name=\"ColorTable\"><Object name=\"ColorControlPoint\"><Field name=\"colors\">1 2</Field>");
        bad.close();
        const QString error = dock.importVisItColorTable(dir.filePath("bad.ct"));
        QVERIFY2(error.contains("bad.ct"), qPrintable(error));
        QCOMPARE(spy.count(), 1);
        QCOMPARE(dock.transferFunction().colors[1].t, 0.6);
    }
    void curveSceneAddDragDelete() {
        TransferFunctionDock dock;
        dock.setVolume(makeVolume());
        TfCurveScene* scene = dock.scene();
        QSignalSpy spy(&dock, &TransferFunctionDock::transferFunctionChanged);
        const int i = scene->addOpacityPoint(0.5, 0.1);
        QCOMPARE(i, 1);
        TransferFunction tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.opacities.size(), std::size_t(3));
        QCOMPARE(tf.opacities[1].t, 0.5);
        QVERIFY(std::abs(tf.opacities[1].opacity - 0.1) < 1e-9);
        scene->moveOpacityPoint(1, 0.25, 0.8); // a drag: through the item's position
        tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.opacities[1].t, 0.25);
        QVERIFY(std::abs(tf.opacities[1].opacity - 0.8) < 1e-9);
        scene->moveOpacityPoint(1, 2.0, -1.0); // dragged off the editor: clamped
        tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.opacities.back().t, 1.0);
        tf.validate();
        scene->selectOpacityPoint(2);
        QKeyEvent del(QEvent::KeyPress, Qt::Key_Delete, Qt::NoModifier);
        QCoreApplication::sendEvent(scene, &del);
        tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.opacities.size(), std::size_t(2));
        // One point of each kind always remains.
        QVERIFY(scene->removeOpacityPoint(0));
        QVERIFY(!scene->removeOpacityPoint(0));
        QCOMPARE(dock.transferFunction().opacities.size(), std::size_t(1));
        const int c = scene->addColorPoint(0.75, QColor(255, 0, 0));
        tf = spy.takeLast().at(0).value<TransferFunction>();
        QCOMPARE(tf.colors[std::size_t(c)].rgb.x, 1.0);
        QCOMPARE(tf.colors[std::size_t(c)].rgb.y, 0.0);
    }
};

QTEST_MAIN(DockTest)
#include "dock_test.moc"
