// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/scale_ticks.h"
#include "model/transfer_function.h"

#include <QColor>
#include <QFont>
#include <QLocale>
#include <QRect>
#include <QRectF>
#include <QSize>
#include <QString>

class QPainter;

namespace slabcast {

/// A tick's label: fixed digits ("0.25", German "0,25"), or mantissa and power of ten ("10⁻²⁷", "2.5×10⁶"), as
/// `ticks` says.
QString tickLabel(const ScaleTick& tick, const ScaleTicks& ticks, const QLocale& locale);

/// The colour legend (scalar bar): the transfer function's colours from the minimum of its range (bottom)
/// to the maximum (top), ticks with labels in the locale's digits (scaleTicks()), the field's name above
/// and "(log)" for a log scale. A plain value that lays itself out and paints with any QPainter: the
/// viewport draws it over the frame; an image can carry it too.
class ColorLegend {
  public:
    void setTransferFunction(const TransferFunction& tf);
    void setTitle(const QString& title) { m_title = title; }
    void setFont(const QFont& font) { m_font = font; }
    void setLocale(const QLocale& locale) { m_locale = locale; }
    /// Text and tick colour: light over a dark background, dark over a light one.
    void setBackground(const QColor& background) { m_background = background; }

    const ScaleTicks& ticks() const { return m_ticks; }
    /// A tick's label: fixed digits ("0.25", German "0,25"), or mantissa and power of ten ("10⁻²⁷", "2.5×10⁶").
    QString label(const ScaleTick& tick) const;

    enum class Orientation { Vertical, Horizontal };
    struct Placement {
        QRect frame;
        Orientation orientation = Orientation::Vertical;
    };
    /// The legend's size in a `picture`: the bar is about 40% of its height (vertical) or width.
    QSize size(const QSize& picture, Orientation orientation) const;
    /// Where the legend hides the least of the data: upright at the right or left edge, vertically centred,
    /// or lying at the bottom or top edge, horizontally centred, whichever frame overlaps the data's
    /// projected bounding rectangle `data` (picture pixels) least; in that order on a tie.
    Placement placement(const QSize& picture, const QRectF& data) const;
    /// Paints it at `where` (from placement()); over the data (`overData`) on a translucent panel.
    void paint(QPainter& painter, const Placement& where, bool overData) const;

  private:
    QColor ink() const;
    QString titleText() const;
    int widestLabel() const;

    TransferFunction m_tf;
    ScaleTicks m_ticks;
    QString m_title;
    QFont m_font;
    QLocale m_locale;
    QColor m_background{25, 25, 25};
};

} // namespace slabcast
