// SPDX-License-Identifier: BSD-3-Clause
#include "data/volume.h"
#include "volume_info_widget.h"

#include <QtTest/QtTest>

using namespace slabcast;

class VolumeInfoWidgetTest : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void showsTheSummary() {
        Volume v;
        v.format = "unit test";
        std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        v.setPositions(p);
        v.addField("temperature", {300.f, 400.f, 500.f, 600.f});
        v.finalize();
        VolumeInfoWidget w;
        w.setVolume("four points", v);
        const QString text = w.summaryText();
        QVERIFY2(text.contains("Points:   4"), qPrintable(text));
        QVERIFY(text.contains("temperature"));
        QVERIFY(text.contains("300 .. 600"));
        w.setMessage("Loading");
        QCOMPARE(w.summaryText(), QString("Loading"));
    }
};

QTEST_MAIN(VolumeInfoWidgetTest)
#include "volume_info_widget_test.moc"
