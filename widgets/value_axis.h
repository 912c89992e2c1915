// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/scale_ticks.h"

#include <QWidget>

namespace slabcast {

/// The value axis under the transfer-function curve: ticks and labels of the range (scaleTicks(), powers of
/// ten on a log scale, the locale's digits) between the pixels where t = 0 and t = 1 lie.
class ValueAxis : public QWidget {
    Q_OBJECT
  public:
    explicit ValueAxis(QWidget* parent = nullptr);
    void setRange(double lo, double hi, ScalarScale scale);
    /// Where t = 0 and t = 1 are, in this widget's pixels.
    void setEnds(int x0, int x1);
    const ScaleTicks& ticks() const { return m_ticks; }
    /// The labels drawn, left to right (those that fit without overlapping).
    QStringList labels() const;
    QSize sizeHint() const override;

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    /// The labelled ticks that fit, with their pixel x.
    std::vector<std::pair<int, QString>> placedLabels() const;

    double m_lo = 0.0, m_hi = 1.0;
    ScalarScale m_scale = ScalarScale::Linear;
    ScaleTicks m_ticks;
    int m_x0 = 0, m_x1 = 100;
};

} // namespace slabcast
