// SPDX-License-Identifier: BSD-3-Clause
#include "color_legend.h"

#include <QFontMetrics>
#include <QLinearGradient>
#include <QPainter>

#include <algorithm>
#include <cmath>

namespace slabcast {

namespace {

constexpr int kMargin = 12;   ///< from the picture's edge
constexpr int kBarWidth = 14;
constexpr int kTickLength = 5;
constexpr int kGap = 4;       ///< between tick and label, title and bar
constexpr int kMaxLabels = 6;

QString superscript(int exponent) {
    static const char16_t digits[] = u"⁰¹²³⁴⁵⁶⁷⁸⁹";
    QString s;
    if (exponent < 0) s += QChar(u'⁻');
    for (QChar c : QString::number(std::abs(exponent))) s += QChar(digits[c.digitValue()]);
    return s;
}

} // namespace

void ColorLegend::setTransferFunction(const TransferFunction& tf) {
    m_tf = tf;
    m_ticks = scaleTicks(tf.rangeMin, tf.rangeMax, tf.scale, kMaxLabels);
}

QString tickLabel(const ScaleTick& tick, const ScaleTicks& ticks, const QLocale& locale) {
    if (!ticks.scientific) return locale.toString(tick.value, 'f', ticks.decimals);
    if (tick.value == 0.0) return locale.toString(0);
    int exponent = int(std::floor(std::log10(std::abs(tick.value))));
    double mantissa = tick.value / std::pow(10.0, exponent);
    if (std::abs(std::abs(mantissa) - 10.0) < 1e-9) { // 9.9999... rounded up
        mantissa /= 10.0;
        ++exponent;
    }
    const QString power = QStringLiteral("10") + superscript(exponent);
    if (std::abs(mantissa - 1.0) < 1e-9) return power;
    if (std::abs(mantissa + 1.0) < 1e-9) return QChar(u'−') + power;
    // Enough digits to tell the ticks apart, trailing zeros dropped (2.5, not 2.50).
    QString m = locale.toString(mantissa, 'f', std::max(1, ticks.decimals));
    const QChar point = locale.decimalPoint().front();
    if (m.contains(point)) {
        while (m.endsWith(locale.zeroDigit())) m.chop(1);
        if (m.endsWith(point)) m.chop(1);
    }
    return m + QChar(u'×') + power;
}

QString ColorLegend::label(const ScaleTick& tick) const { return tickLabel(tick, m_ticks, m_locale); }

QColor ColorLegend::ink() const {
    return m_background.lightnessF() > 0.55 ? QColor(20, 20, 20) : QColor(235, 235, 235);
}

QString ColorLegend::titleText() const {
    return m_tf.scale == ScalarScale::Log ? m_title + QStringLiteral(" (log)") : m_title;
}

int ColorLegend::widestLabel() const {
    const QFontMetrics fm(m_font);
    int widest = 0;
    for (const ScaleTick& t : m_ticks.ticks)
        if (t.labelled) widest = std::max(widest, fm.horizontalAdvance(label(t)));
    return widest;
}

QSize ColorLegend::size(const QSize& picture, Orientation orientation) const {
    const QFontMetrics fm(m_font);
    const int title = fm.horizontalAdvance(titleText());
    if (orientation == Orientation::Vertical) {
        const int bar = std::clamp(int(std::lround(0.4 * picture.height())), 60, 400);
        const int width = std::max(kBarWidth + kTickLength + kGap + widestLabel(), title);
        return {width + 2 * kGap, fm.height() + kGap + bar + fm.height() + 2 * kGap}; // title, bar, half labels
    }
    const int bar = std::clamp(int(std::lround(0.4 * picture.width())), 100, 400);
    const int width = std::max(bar + widestLabel(), title); // half a label beyond each end
    return {width + 2 * kGap, fm.height() + kGap + kBarWidth + kTickLength + fm.height() + 2 * kGap};
}

ColorLegend::Placement ColorLegend::placement(const QSize& picture, const QRectF& data) const {
    // At the edge, or closer to it when the data reaches nearer than the margin, as long as it stays inside.
    const QSize v = size(picture, Orientation::Vertical);
    const QSize h = size(picture, Orientation::Horizontal);
    const int vTop = std::max(0, (picture.height() - v.height()) / 2);
    const int hLeft = std::max(0, (picture.width() - h.width()) / 2);
    const int rightX = std::max(picture.width() - kMargin - v.width(),
                                std::min(int(std::ceil(data.right())) + 2, picture.width() - 2 - v.width()));
    const int leftX = std::min(kMargin, std::max(2, int(std::floor(data.left())) - 2 - v.width()));
    const int bottomY = std::max(picture.height() - kMargin - h.height(),
                                 std::min(int(std::ceil(data.bottom())) + 2, picture.height() - 2 - h.height()));
    const int topY = std::min(kMargin, std::max(2, int(std::floor(data.top())) - 2 - h.height()));
    const Placement candidates[] = {
        {QRect(rightX, vTop, v.width(), v.height()), Orientation::Vertical},
        {QRect(hLeft, bottomY, h.width(), h.height()), Orientation::Horizontal},
        {QRect(leftX, vTop, v.width(), v.height()), Orientation::Vertical},
        {QRect(hLeft, topY, h.width(), h.height()), Orientation::Horizontal},
    };
    auto overlap = [&](const QRect& r) {
        const QRectF i = QRectF(r).intersected(data);
        return i.isEmpty() ? 0.0 : i.width() * i.height();
    };
    const Placement* best = &candidates[0];
    for (const Placement& c : candidates)
        if (overlap(c.frame) < overlap(best->frame)) best = &c;
    return *best;
}

void ColorLegend::paint(QPainter& painter, const Placement& where, bool overData) const {
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing, false);
    painter.setFont(m_font);
    const QFontMetrics fm(m_font);
    if (overData) {
        QColor panel = m_background;
        panel.setAlphaF(0.7);
        painter.fillRect(where.frame, panel);
    }
    const QRect inner = where.frame.adjusted(kGap, kGap, -kGap, -kGap);
    painter.setPen(ink());
    painter.drawText(QRect(inner.left(), inner.top(), inner.width(), fm.height()), Qt::AlignLeft | Qt::AlignVCenter,
                     titleText());

    // The bar: t = 0 at the bottom (or the left), colours as the transfer function has them (the picture shows
    // them as they are, no sRGB encode), sampled finely enough for any control points.
    const bool vertical = where.orientation == Orientation::Vertical;
    const int barStart = inner.top() + fm.height() + kGap;
    const int halfLabel = (widestLabel() + 1) / 2;
    const QRect bar = vertical ? QRect(inner.left(), barStart + fm.height() / 2, kBarWidth,
                                       std::max(1, inner.bottom() - fm.height() / 2 - barStart - fm.height() / 2))
                               : QRect(inner.left() + halfLabel, barStart,
                                       std::max(1, inner.width() - 2 * halfLabel), kBarWidth);
    QLinearGradient gradient(vertical ? bar.bottomLeft() : bar.topLeft(), vertical ? bar.topLeft() : bar.topRight());
    constexpr int kStops = 64;
    for (int i = 0; i <= kStops; ++i) {
        const double t = double(i) / kStops;
        const glm::dvec3 c = m_tf.colors.empty() ? glm::dvec3(t) : m_tf.colorAt(t);
        gradient.setColorAt(t, QColor::fromRgbF(float(c.x), float(c.y), float(c.z)));
    }
    painter.fillRect(bar, gradient);
    painter.drawRect(bar.adjusted(0, 0, -1, -1));

    for (const ScaleTick& tick : m_ticks.ticks) {
        const int length = tick.labelled ? kTickLength : kTickLength / 2 + 1;
        if (vertical) {
            const int y = bar.bottom() - int(std::lround(tick.t * (bar.height() - 1)));
            painter.drawLine(bar.right() + 1, y, bar.right() + length, y);
            if (!tick.labelled) continue;
            const QRect text(bar.right() + kTickLength + kGap, y - fm.height() / 2, inner.right() - bar.right(),
                             fm.height());
            painter.drawText(text, Qt::AlignLeft | Qt::AlignVCenter, label(tick));
        } else {
            const int x = bar.left() + int(std::lround(tick.t * (bar.width() - 1)));
            painter.drawLine(x, bar.bottom() + 1, x, bar.bottom() + length);
            if (!tick.labelled) continue;
            const QRect text(x - halfLabel - kGap, bar.bottom() + kTickLength + 1, 2 * (halfLabel + kGap), fm.height());
            painter.drawText(text, Qt::AlignHCenter | Qt::AlignVCenter, label(tick));
        }
    }
    painter.restore();
}

} // namespace slabcast
