// SPDX-License-Identifier: BSD-3-Clause
#include "tf_curve_scene.h"

#include "data/error.h"

#include <QColorDialog>
#include <QGraphicsEllipseItem>
#include <QGraphicsPathItem>
#include <QGraphicsRectItem>
#include <QGraphicsSceneMouseEvent>
#include <QGraphicsView>
#include <QKeyEvent>
#include <QLinearGradient>
#include <QPainterPath>

#include <algorithm>
#include <cmath>
#include <string>

namespace slabcast {

namespace {
constexpr double kRadius = 5.0; // pixels: points keep their size whatever the view's scale
double barCentre() { return TfCurveScene::kBarTop + 0.5 * TfCurveScene::kBarHeight; }
} // namespace

/// A draggable control point; colour points move along the bar only.
class TfCurveScene::PointItem : public QGraphicsEllipseItem {
  public:
    PointItem(TfCurveScene* scene, bool colorPoint, const glm::dvec3& rgb)
        : QGraphicsEllipseItem(-kRadius, -kRadius, 2 * kRadius, 2 * kRadius), m_scene(scene),
          m_colorPoint(colorPoint), m_rgb(rgb) {
        setFlags(ItemIsMovable | ItemIsSelectable | ItemIgnoresTransformations | ItemSendsGeometryChanges);
        setZValue(2);
        updateBrush();
    }
    bool isColorPoint() const { return m_colorPoint; }
    double t() const { return pos().x() / kWidth; }
    double opacity() const { return 1.0 - pos().y() / kCurveHeight; }
    const glm::dvec3& rgb() const { return m_rgb; }
    void setRgb(const glm::dvec3& rgb) {
        m_rgb = rgb;
        updateBrush();
    }

  protected:
    QVariant itemChange(GraphicsItemChange change, const QVariant& value) override {
        if (change == ItemPositionChange) {
            QPointF p = value.toPointF();
            p.setX(std::clamp(p.x(), 0.0, kWidth));
            p.setY(m_colorPoint ? barCentre() : std::clamp(p.y(), 0.0, kCurveHeight));
            return p;
        }
        if (change == ItemPositionHasChanged && m_scene) m_scene->pointMoved();
        if (change == ItemSelectedHasChanged) setPen(QPen(isSelected() ? Qt::yellow : Qt::black, 1.5));
        return QGraphicsEllipseItem::itemChange(change, value);
    }

  private:
    void updateBrush() { setBrush(m_colorPoint ? QBrush(toDisplayColor(m_rgb)) : QBrush(Qt::white)); }
    TfCurveScene* m_scene;
    bool m_colorPoint;
    glm::dvec3 m_rgb;
};

TfCurveScene::TfCurveScene(QObject* parent) : QGraphicsScene(parent) {
    setSceneRect(-8, -8, kWidth + 16, kBarTop + kBarHeight + 16);
    addRect(QRectF(0, 0, kWidth, kCurveHeight), QPen(Qt::gray), QBrush(QColor(40, 40, 44)))->setZValue(-2);
    m_histogram = addPath(QPainterPath(), Qt::NoPen, QBrush(QColor(110, 110, 120)));
    m_histogram->setZValue(-1);
    m_curve = addPath(QPainterPath(), QPen(QColor(240, 240, 240), 0));
    m_curve->setZValue(1);
    m_bar = addRect(QRectF(0, kBarTop, kWidth, kBarHeight), QPen(Qt::gray, 0));
    m_bar->setZValue(0);
}

TfCurveScene::~TfCurveScene() {
    // The items go with the scene; they must not call back while it is destroyed.
    m_silent = true;
    for (PointItem* p : m_opacity) p->setFlag(QGraphicsItem::ItemSendsGeometryChanges, false);
    for (PointItem* p : m_color) p->setFlag(QGraphicsItem::ItemSendsGeometryChanges, false);
    clear();
}

// The transfer function's colours are display values, as in ParaView's presets and as the viewport shows
// them (issue 17): the swatch and the colour dialog show the same values, no sRGB encode.
QColor TfCurveScene::toDisplayColor(const glm::dvec3& c) {
    return QColor::fromRgbF(float(std::clamp(c.x, 0.0, 1.0)), float(std::clamp(c.y, 0.0, 1.0)),
                            float(std::clamp(c.z, 0.0, 1.0)));
}

glm::dvec3 TfCurveScene::fromDisplayColor(const QColor& c) {
    return {c.redF(), c.greenF(), c.blueF()};
}

TfCurveScene::PointItem* TfCurveScene::makePoint(bool colorPoint, double t, double opacity, const glm::dvec3& rgb) {
    auto* item = new PointItem(this, colorPoint, rgb);
    const bool silent = std::exchange(m_silent, true);
    addItem(item);
    item->setPos(std::clamp(t, 0.0, 1.0) * kWidth, colorPoint ? barCentre() : (1.0 - std::clamp(opacity, 0.0, 1.0)) * kCurveHeight);
    m_silent = silent;
    (colorPoint ? m_color : m_opacity).push_back(item);
    return item;
}

void TfCurveScene::setPoints(const std::vector<ColorPoint>& colors, const std::vector<OpacityPoint>& opacities) {
    const bool silent = std::exchange(m_silent, true);
    for (PointItem* p : m_opacity) delete p;
    for (PointItem* p : m_color) delete p;
    m_opacity.clear();
    m_color.clear();
    for (const ColorPoint& c : colors) makePoint(true, c.t, 0.0, c.rgb);
    for (const OpacityPoint& o : opacities) makePoint(false, o.t, o.opacity, {});
    m_silent = silent;
    refresh();
}

void TfCurveScene::setHistogram(const std::vector<Bar>& bars) {
    QPainterPath path;
    for (const Bar& b : bars) {
        const double x0 = std::clamp(b.t0, 0.0, 1.0) * kWidth, x1 = std::clamp(b.t1, 0.0, 1.0) * kWidth;
        if (x1 <= x0 || b.height <= 0.0) continue;
        const double h = std::clamp(b.height, 0.0, 1.0) * kCurveHeight;
        path.addRect(QRectF(x0, kCurveHeight - h, x1 - x0, h));
    }
    m_histogram->setPath(path);
}

int TfCurveScene::selectedOpacityPoint() const {
    int found = -1;
    const std::vector<PointItem*> points = sorted(false);
    for (std::size_t i = 0; i < points.size(); ++i)
        if (points[i]->isSelected()) {
            if (found >= 0) return -1;
            found = int(i);
        }
    return found;
}

std::vector<TfCurveScene::PointItem*> TfCurveScene::sorted(bool colorPoints) const {
    std::vector<PointItem*> items = colorPoints ? m_color : m_opacity;
    std::stable_sort(items.begin(), items.end(), [](PointItem* a, PointItem* b) { return a->pos().x() < b->pos().x(); });
    return items;
}

std::vector<OpacityPoint> TfCurveScene::opacityPoints() const {
    std::vector<OpacityPoint> out;
    for (PointItem* p : sorted(false)) out.push_back({p->t(), p->opacity()});
    return out;
}

std::vector<ColorPoint> TfCurveScene::colorPoints() const {
    std::vector<ColorPoint> out;
    for (PointItem* p : sorted(true)) out.push_back({p->t(), p->rgb()});
    return out;
}

static void checkIndex(int index, std::size_t size, const char* what) {
    if (index < 0 || std::size_t(index) >= size)
        throw RangeError(std::string(what) + " index " + std::to_string(index) + " outside [0, " +
                         std::to_string(size) + ")");
}

int TfCurveScene::addOpacityPoint(double t, double opacity) {
    PointItem* item = makePoint(false, t, opacity, {});
    refresh();
    Q_EMIT changed();
    const auto s = sorted(false);
    return int(std::find(s.begin(), s.end(), item) - s.begin());
}

void TfCurveScene::moveOpacityPoint(int index, double t, double opacity) {
    checkIndex(index, m_opacity.size(), "opacity point");
    sorted(false)[std::size_t(index)]->setPos(std::clamp(t, 0.0, 1.0) * kWidth,
                                              (1.0 - std::clamp(opacity, 0.0, 1.0)) * kCurveHeight);
}

bool TfCurveScene::removeOpacityPoint(int index) {
    checkIndex(index, m_opacity.size(), "opacity point");
    return removePoint(sorted(false)[std::size_t(index)]);
}

int TfCurveScene::addColorPoint(double t, const QColor& color) {
    PointItem* item = makePoint(true, t, 0.0, fromDisplayColor(color));
    refresh();
    Q_EMIT changed();
    const auto s = sorted(true);
    return int(std::find(s.begin(), s.end(), item) - s.begin());
}

void TfCurveScene::setColorPointColor(int index, const QColor& color) {
    checkIndex(index, m_color.size(), "colour point");
    sorted(true)[std::size_t(index)]->setRgb(fromDisplayColor(color));
    refresh();
    Q_EMIT changed();
}

bool TfCurveScene::removeColorPoint(int index) {
    checkIndex(index, m_color.size(), "colour point");
    return removePoint(sorted(true)[std::size_t(index)]);
}

void TfCurveScene::selectOpacityPoint(int index) {
    checkIndex(index, m_opacity.size(), "opacity point");
    clearSelection();
    sorted(false)[std::size_t(index)]->setSelected(true);
}

bool TfCurveScene::removePoint(PointItem* item) {
    auto& list = item->isColorPoint() ? m_color : m_opacity;
    if (list.size() <= 1) return false;
    list.erase(std::find(list.begin(), list.end(), item));
    delete item;
    refresh();
    Q_EMIT changed();
    return true;
}

void TfCurveScene::pointMoved() {
    if (m_silent) return;
    refresh();
    Q_EMIT changed();
}

void TfCurveScene::refresh() {
    QPainterPath curve;
    const auto ops = opacityPoints();
    if (!ops.empty()) {
        auto y = [](double a) { return (1.0 - a) * kCurveHeight; };
        curve.moveTo(0.0, y(ops.front().opacity));
        for (const OpacityPoint& o : ops) curve.lineTo(o.t * kWidth, y(o.opacity));
        curve.lineTo(kWidth, y(ops.back().opacity));
    }
    m_curve->setPath(curve);
    QLinearGradient gradient(0.0, 0.0, kWidth, 0.0);
    for (const ColorPoint& c : colorPoints()) gradient.setColorAt(c.t, toDisplayColor(c.rgb));
    m_bar->setBrush(gradient);
}

TfCurveScene::PointItem* TfCurveScene::pointAt(const QPointF& scenePos) const {
    const QTransform view = views().isEmpty() ? QTransform() : views().first()->transform();
    for (QGraphicsItem* item : items(scenePos, Qt::IntersectsItemShape, Qt::DescendingOrder, view))
        if (auto* p = dynamic_cast<PointItem*>(item)) return p;
    return nullptr;
}

void TfCurveScene::mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) {
    const QPointF pos = event->scenePos();
    const double t = std::clamp(pos.x() / kWidth, 0.0, 1.0);
    PointItem* hit = pointAt(pos);
    if (hit && hit->isColorPoint()) {
        const QColor c = QColorDialog::getColor(toDisplayColor(hit->rgb()), nullptr, tr("Colour point"));
        if (c.isValid()) {
            hit->setRgb(fromDisplayColor(c));
            refresh();
            Q_EMIT changed();
        }
    } else if (!hit && pos.y() >= kBarTop - 4.0) {
        TransferFunction probe;
        probe.colors = colorPoints();
        const QColor c = QColorDialog::getColor(toDisplayColor(probe.colorAt(t)), nullptr, tr("New colour point"));
        if (c.isValid()) addColorPoint(t, c);
    } else if (!hit && pos.y() <= kCurveHeight + 4.0) {
        addOpacityPoint(t, 1.0 - pos.y() / kCurveHeight);
    }
    event->accept();
}

void TfCurveScene::mousePressEvent(QGraphicsSceneMouseEvent* event) {
    if (event->button() == Qt::RightButton) {
        if (PointItem* hit = pointAt(event->scenePos())) {
            removePoint(hit);
            event->accept();
            return;
        }
    }
    QGraphicsScene::mousePressEvent(event);
}

void TfCurveScene::keyPressEvent(QKeyEvent* event) {
    if (event->key() == Qt::Key_Delete || event->key() == Qt::Key_Backspace) {
        std::vector<PointItem*> doomed;
        for (QGraphicsItem* item : selectedItems())
            if (auto* p = dynamic_cast<PointItem*>(item)) doomed.push_back(p);
        for (PointItem* p : doomed) removePoint(p);
        event->accept();
        return;
    }
    QGraphicsScene::keyPressEvent(event);
}

} // namespace slabcast
