// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/transfer_function.h"

#include <QColor>
#include <QGraphicsScene>

#include <vector>

class QGraphicsPathItem;
class QGraphicsRectItem;

namespace slabcast {

/// The transfer-function curve editor's scene: the field's histogram (heights in [0, 1], log counts),
/// the opacity curve with its control points, and below it the colour points on a gradient bar.
/// Scene coordinates: x = t * kWidth; the curve area has y = (1 - opacity) * kCurveHeight; the bar lies
/// at [kBarTop, kBarTop + kBarHeight]. A view shows it scaled to its size.
///
/// Users double click to add an opacity point (curve area) or a colour point (bar; a colour dialog asks
/// for its colour; double click on a colour point changes it), drag points, and delete them with the
/// Delete key (the selected ones) or a right click. One point of each kind always remains.
class TfCurveScene : public QGraphicsScene {
    Q_OBJECT
  public:
    static constexpr double kWidth = 400.0;
    static constexpr double kCurveHeight = 150.0;
    static constexpr double kBarTop = 158.0;
    static constexpr double kBarHeight = 18.0;

    /// One histogram bar over [t0, t1] of normalized coordinates, `height` in [0, 1].
    struct Bar {
        double t0 = 0.0;
        double t1 = 0.0;
        double height = 0.0;
    };

    explicit TfCurveScene(QObject* parent = nullptr);
    ~TfCurveScene() override;

    /// Replaces every point by those of `tf` (only its colours and opacities are used). No changed().
    void setPoints(const std::vector<ColorPoint>& colors, const std::vector<OpacityPoint>& opacities);
    void setHistogram(const std::vector<Bar>& bars);

    /// The points, sorted by t.
    std::vector<OpacityPoint> opacityPoints() const;
    std::vector<ColorPoint> colorPoints() const;

    /// Editing as the mouse does; each emits changed(). t and opacity are clamped to [0, 1]; indices are
    /// into the sorted lists and throw RangeError when out of range. Removing the last point of a kind
    /// does nothing and returns false.
    int addOpacityPoint(double t, double opacity);
    void moveOpacityPoint(int index, double t, double opacity);
    bool removeOpacityPoint(int index);
    int addColorPoint(double t, const QColor& color);
    void setColorPointColor(int index, const QColor& color);
    bool removeColorPoint(int index);
    /// Selects opacity point `index` (as a click does), e.g. before a Delete key press.
    void selectOpacityPoint(int index);
    /// The index (into the sorted opacity points) of the one selected opacity point; -1 when none or several
    /// are selected.
    int selectedOpacityPoint() const;

    /// A transfer-function colour (rgb in [0, 1], clamped) <-> the QColor of its swatch and the colour dialog:
    /// the same values, no sRGB or other transfer curve (the viewport shows the colour so, as ParaView does).
    static QColor toDisplayColor(const glm::dvec3& rgb);
    static glm::dvec3 fromDisplayColor(const QColor& color);

  Q_SIGNALS:
    /// A point was added, moved, recoloured or deleted.
    void changed();

  protected:
    void mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) override;
    void mousePressEvent(QGraphicsSceneMouseEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

  private:
    class PointItem;
    friend class PointItem;
    PointItem* makePoint(bool colorPoint, double t, double opacity, const glm::dvec3& rgb);
    PointItem* pointAt(const QPointF& scenePos) const;
    std::vector<PointItem*> sorted(bool colorPoints) const;
    bool removePoint(PointItem* item);
    void pointMoved();
    void refresh();

    std::vector<PointItem*> m_opacity;
    std::vector<PointItem*> m_color;
    QGraphicsPathItem* m_histogram;
    QGraphicsPathItem* m_curve;
    QGraphicsRectItem* m_bar;
    bool m_silent = false;
};

} // namespace slabcast
