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

QString ColorLegend::label(const ScaleTick& tick) const {
    if (!m_ticks.scientific) return m_locale.toString(tick.value, 'f', m_ticks.decimals);
    if (tick.value == 0.0) return m_locale.toString(0);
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
    QString m = m_locale.toString(mantissa, 'f', std::max(1, m_ticks.decimals));
    const QChar point = m_locale.decimalPoint().front();
    if (m.contains(point)) {
        while (m.endsWith(m_locale.zeroDigit())) m.chop(1);
        if (m.endsWith(point)) m.chop(1);
    }
    return m + QChar(u'×') + power;
}

int ColorLegend::barHeight(int pictureHeight) const {
    return std::clamp(int(std::lround(0.4 * pictureHeight)), 60, 400);
}

QColor ColorLegend::ink() const {
    return m_background.lightnessF() > 0.55 ? QColor(20, 20, 20) : QColor(235, 235, 235);
}

QSize ColorLegend::size(int pictureHeight) const {
    const QFontMetrics fm(m_font);
    int labels = 0;
    for (const ScaleTick& t : m_ticks.ticks)
        if (t.labelled) labels = std::max(labels, fm.horizontalAdvance(label(t)));
    const QString title = m_tf.scale == ScalarScale::Log ? m_title + QStringLiteral(" (log)") : m_title;
    const int width = std::max(kBarWidth + kTickLength + kGap + labels, fm.horizontalAdvance(title));
    const int height = fm.height() + kGap + barHeight(pictureHeight) + fm.height(); // title, bar, half labels
    return {width + 2 * kGap, height + 2 * kGap};
}

QRect ColorLegend::placement(const QSize& picture, const QRectF& data) const {
    const QSize s = size(picture.height());
    const int top = std::max(0, (picture.height() - s.height()) / 2);
    // At the edge, or closer to it when the data reaches nearer than the margin (a narrow picture), as long
    // as it stays inside the picture.
    const int rightX = std::max(picture.width() - kMargin - s.width(),
                                std::min(int(std::ceil(data.right())) + 2, picture.width() - 2 - s.width()));
    const int leftX = std::min(kMargin, std::max(2, int(std::floor(data.left())) - 2 - s.width()));
    const QRect right(rightX, top, s.width(), s.height());
    const QRect left(leftX, top, s.width(), s.height());
    auto overlap = [&](const QRect& r) {
        const QRectF i = QRectF(r).intersected(data);
        return i.isEmpty() ? 0.0 : i.width() * i.height();
    };
    return overlap(left) < overlap(right) ? left : right;
}

void ColorLegend::paint(QPainter& painter, const QRect& frame, bool overData) const {
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing, false);
    painter.setFont(m_font);
    const QFontMetrics fm(m_font);
    if (overData) {
        QColor panel = m_background;
        panel.setAlphaF(0.7);
        painter.fillRect(frame, panel);
    }
    const QRect inner = frame.adjusted(kGap, kGap, -kGap, -kGap);
    const QString title = m_tf.scale == ScalarScale::Log ? m_title + QStringLiteral(" (log)") : m_title;
    painter.setPen(ink());
    painter.drawText(QRect(inner.left(), inner.top(), inner.width(), fm.height()), Qt::AlignLeft | Qt::AlignVCenter,
                     title);

    // The bar: t = 0 at the bottom, colours as the transfer function has them (the picture shows them as they
    // are, no sRGB encode), sampled finely enough for any control points.
    const int barTop = inner.top() + fm.height() + kGap + fm.height() / 2;
    const int barBottom = inner.bottom() - fm.height() / 2;
    const QRect bar(inner.left(), barTop, kBarWidth, std::max(1, barBottom - barTop));
    QLinearGradient gradient(bar.bottomLeft(), bar.topLeft());
    constexpr int kStops = 64;
    for (int i = 0; i <= kStops; ++i) {
        const double t = double(i) / kStops;
        const glm::dvec3 c = m_tf.colors.empty() ? glm::dvec3(t) : m_tf.colorAt(t);
        gradient.setColorAt(t, QColor::fromRgbF(float(c.x), float(c.y), float(c.z)));
    }
    painter.fillRect(bar, gradient);
    painter.drawRect(bar.adjusted(0, 0, -1, -1));

    for (const ScaleTick& tick : m_ticks.ticks) {
        const int y = bar.bottom() - int(std::lround(tick.t * (bar.height() - 1)));
        const int length = tick.labelled ? kTickLength : kTickLength / 2 + 1;
        painter.drawLine(bar.right() + 1, y, bar.right() + length, y);
        if (!tick.labelled) continue;
        const QRect text(bar.right() + kTickLength + kGap, y - fm.height() / 2, inner.right() - bar.right(), fm.height());
        painter.drawText(text, Qt::AlignLeft | Qt::AlignVCenter, label(tick));
    }
    painter.restore();
}

} // namespace slabcast
