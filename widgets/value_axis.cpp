// SPDX-License-Identifier: BSD-3-Clause
#include "value_axis.h"

#include "color_legend.h"

#include <QPainter>

#include <cmath>

namespace slabcast {

ValueAxis::ValueAxis(QWidget* parent) : QWidget(parent) {
    setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
}

void ValueAxis::setRange(double lo, double hi, ScalarScale scale) {
    m_lo = lo;
    m_hi = hi;
    m_scale = scale;
    // About one label per 70 pixels.
    m_ticks = scaleTicks(lo, hi, scale, std::clamp((m_x1 - m_x0) / 70, 2, 8));
    update();
}

void ValueAxis::setEnds(int x0, int x1) {
    if (x0 == m_x0 && x1 == m_x1) return;
    m_x0 = x0;
    m_x1 = x1;
    setRange(m_lo, m_hi, m_scale);
}

QSize ValueAxis::sizeHint() const { return {200, fontMetrics().height() + 6}; }

std::vector<std::pair<int, QString>> ValueAxis::placedLabels() const {
    std::vector<std::pair<int, QString>> out;
    const QLocale locale;
    int right = -1000000; // the right end of the last label placed
    for (const ScaleTick& t : m_ticks.ticks) {
        if (!t.labelled) continue;
        const QString text = tickLabel(t, m_ticks, locale);
        const int x = m_x0 + int(std::lround(t.t * (m_x1 - m_x0)));
        const int half = fontMetrics().horizontalAdvance(text) / 2 + 3;
        if (x - half < right || x - half < 0 || x + half > width()) continue;
        out.emplace_back(x, text);
        right = x + half;
    }
    return out;
}

QStringList ValueAxis::labels() const {
    QStringList out;
    for (const auto& [x, text] : placedLabels()) out << text;
    return out;
}

void ValueAxis::paintEvent(QPaintEvent*) {
    QPainter painter(this);
    painter.setPen(palette().color(QPalette::WindowText));
    for (const ScaleTick& t : m_ticks.ticks) {
        const int x = m_x0 + int(std::lround(t.t * (m_x1 - m_x0)));
        painter.drawLine(x, 0, x, t.labelled ? 4 : 2);
    }
    const int h = fontMetrics().height();
    for (const auto& [x, text] : placedLabels())
        painter.drawText(QRect(x - 100, 5, 200, h), Qt::AlignHCenter | Qt::AlignTop, text);
}

} // namespace slabcast
