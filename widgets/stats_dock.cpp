// SPDX-License-Identifier: BSD-3-Clause
#include "stats_dock.h"

#include "locale_numbers.h"


#include <QFormLayout>
#include <QLabel>
#include <QLocale>
#include <QPainter>
#include <QVBoxLayout>

#include <algorithm>

namespace slabcast {

/// The frame-time plot: one bar per recent frame, with the 33 ms (30 fps) line.
class StatsDock::Plot : public QWidget {
  public:
    Plot(const std::deque<double>& times, QWidget* parent) : QWidget(parent), m_times(times) {
        setMinimumHeight(60);
        setToolTip(StatsDock::tr("Recent frame times; the line is 33 ms (30 frames per second)"));
    }

  protected:
    void paintEvent(QPaintEvent*) override {
        QPainter p(this);
        p.fillRect(rect(), palette().base());
        if (m_times.empty()) return;
        const double top = std::max(0.05, *std::max_element(m_times.begin(), m_times.end()) * 1.1);
        const double w = double(width()) / double(StatsDock::kHistory);
        const double h = height();
        const std::size_t first = StatsDock::kHistory - m_times.size();
        for (std::size_t i = 0; i < m_times.size(); ++i) {
            const double bar = h * std::min(1.0, m_times[i] / top);
            p.fillRect(QRectF((double(first + i)) * w, h - bar, std::max(1.0, w - 1.0), bar),
                       m_times[i] <= 1.0 / 30.0 ? QColor(70, 150, 80) : QColor(200, 120, 40));
        }
        p.setPen(QPen(palette().text().color(), 1, Qt::DashLine));
        const double y = h - h * (1.0 / 30.0) / top;
        p.drawLine(QPointF(0, y), QPointF(width(), y));
    }

  private:
    const std::deque<double>& m_times;
};

namespace {
struct Row {
    const char* key;
    const char* label;
};
// The labels are translated where the rows are made (QT_TRANSLATE_NOOP marks them for lupdate).
constexpr Row kRows[] = {
    {"level", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Level")},
    {"points", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Points")},
    {"slabs", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Slabs (drawn / all)")},
    {"triangles", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Triangles drawn")},
    {"culled", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Triangles culled")},
    {"transform", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Transform")},
    {"slice", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Slice (all workers)")},
    {"mesh", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Mesh (all workers)")},
    {"cull", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Cull (all workers)")},
    {"composite", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Composite")},
    {"frame", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Frame")},
    {"fps", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Frames per second")},
    {"memory", QT_TRANSLATE_NOOP("slabcast::StatsDock", "Memory (all levels)")},
};
} // namespace

StatsDock::StatsDock(QWidget* parent) : QDockWidget(tr("Stats"), parent) {
    setObjectName("StatsDock");
    m_body = new QWidget(this);
    auto* layout = new QVBoxLayout(m_body);
    auto* form = new QFormLayout;
    for (const Row& row : kRows) {
        auto* value = new QLabel(QStringLiteral("-"), m_body);
        value->setObjectName(QString::fromLatin1(row.key));
        value->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
        form->addRow(tr(row.label), value);
    }
    layout->addLayout(form);
    m_plot = new Plot(m_times, m_body);
    layout->addWidget(m_plot, 1);
    setWidget(m_body);
}

QLabel* StatsDock::label(const QString& key) const { return m_body->findChild<QLabel*>(key); }

QString StatsDock::valueText(const QString& key) const {
    const QLabel* l = label(key);
    return l ? l->text() : QString();
}

void StatsDock::setMemoryBytes(std::uint64_t bytes) {
    label("memory")->setText(bytesText(bytes));
}

void StatsDock::addFrame(int level, const FrameStats& s, double seconds) {
    const QLocale locale;
    auto ms = [&locale](double t) { return millisecondsText(t, locale); };
    label("level")->setText(QString::number(level));
    label("points")->setText(locale.toString(qulonglong(s.points)));
    label("slabs")->setText(tr("%1 / %2").arg(locale.toString(qulonglong(s.deliveredSlabs)),
                                              locale.toString(qulonglong(s.slabs))));
    label("triangles")->setText(locale.toString(qulonglong(s.triangles)));
    label("culled")->setText(locale.toString(qulonglong(s.culledTriangles)));
    label("transform")->setText(ms(s.transformSeconds));
    label("slice")->setText(ms(s.sliceSeconds));
    label("mesh")->setText(s.reusedMeshes ? tr("re-used") : ms(s.meshSeconds));
    label("cull")->setText(ms(s.cullSeconds));
    label("composite")->setText(ms(s.consumeSeconds));
    label("frame")->setText(ms(seconds));
    label("fps")->setText(seconds > 0.0 ? locale.toString(1.0 / seconds, 'f', 1) : QStringLiteral("-"));
    m_times.push_back(seconds);
    while (m_times.size() > kHistory) m_times.pop_front();
    m_plot->update();
}

} // namespace slabcast
