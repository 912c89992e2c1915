// SPDX-License-Identifier: BSD-3-Clause
#include "transfer_function_dock.h"

#include "value_axis.h"

#include "data/error.h"
#include "model/transfer_function_io.h"
#include "model/visit_color_table.h"
#include "scientific_spin_box.h"
#include "tf_curve_scene.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGraphicsView>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace slabcast {

namespace {
struct Preset {
    const char* name;
    std::vector<ColorPoint> colors;
};

const std::vector<Preset>& presets() {
    static const std::vector<Preset> kPresets = {
        {QT_TRANSLATE_NOOP("slabcast::TransferFunctionDock", "Cool to warm"),
         {{0.0, {0.230, 0.299, 0.754}}, {0.5, {0.865, 0.865, 0.865}}, {1.0, {0.706, 0.016, 0.150}}}},
        {QT_TRANSLATE_NOOP("slabcast::TransferFunctionDock", "Greyscale"), {{0.0, {0.0, 0.0, 0.0}}, {1.0, {1.0, 1.0, 1.0}}}},
        {QT_TRANSLATE_NOOP("slabcast::TransferFunctionDock", "Viridis"),
         {{0.0, {0.267, 0.005, 0.329}},
          {0.25, {0.229, 0.322, 0.546}},
          {0.5, {0.128, 0.567, 0.551}},
          {0.75, {0.369, 0.789, 0.383}},
          {1.0, {0.993, 0.906, 0.144}}}},
        {QT_TRANSLATE_NOOP("slabcast::TransferFunctionDock", "Black body"),
         {{0.0, {0.0, 0.0, 0.0}}, {0.4, {0.9, 0.1, 0.0}}, {0.8, {1.0, 0.9, 0.0}}, {1.0, {1.0, 1.0, 1.0}}}},
    };
    return kPresets;
}

QDoubleSpinBox* numberBox(QWidget* parent, double min, double max) {
    auto* box = new ScientificSpinBox(parent);
    box->setRange(min, max);
    return box;
}
} // namespace

TransferFunctionDock::TransferFunctionDock(QWidget* parent) : QDockWidget(tr("Transfer function"), parent) {
    setObjectName("TransferFunctionDock");
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    auto* form = new QFormLayout;
    m_fieldBox = new QComboBox(body);
    form->addRow(tr("Field:"), m_fieldBox);
    layout->addLayout(form);
    m_note = new QLabel(body);
    m_note->setObjectName("fieldNote");
    m_note->setWordWrap(true);
    layout->addWidget(m_note);

    m_scene = new TfCurveScene(this);
    m_view = new QGraphicsView(m_scene, body);
    m_view->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_view->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_view->setRenderHint(QPainter::Antialiasing);
    m_view->setMinimumSize(240, 140);
    m_view->setToolTip(tr("Double click: add a point (on the bar: a colour point). Drag: move. "
                          "Right click or Delete: remove."));
    m_view->installEventFilter(this);
    m_view->viewport()->installEventFilter(this);
    layout->addWidget(m_view, 1);
    m_axis = new ValueAxis(body);
    layout->addWidget(m_axis);
    // The selected opacity point, read and typed: its value (in the field's units) and opacity.
    auto* pointRow = new QHBoxLayout;
    m_pointValue = numberBox(body, -1e300, 1e300);
    m_pointValue->setToolTip(tr("The selected opacity point's value"));
    m_pointOpacity = new QDoubleSpinBox(body);
    m_pointOpacity->setRange(0.0, 1.0);
    m_pointOpacity->setDecimals(3);
    m_pointOpacity->setSingleStep(0.05);
    m_pointOpacity->setToolTip(tr("The selected opacity point's opacity (per unit distance)"));
    pointRow->addWidget(m_pointValue, 2);
    pointRow->addWidget(new QLabel(tr("opacity"), body));
    pointRow->addWidget(m_pointOpacity, 1);

    auto* range = new QHBoxLayout;
    m_min = numberBox(body, -1e300, 1e300);
    m_max = numberBox(body, -1e300, 1e300);
    m_resetRange = new QPushButton(tr("Reset to data"), body);
    range->addWidget(m_min);
    range->addWidget(m_max);
    range->addWidget(m_resetRange);
    auto* form2 = new QFormLayout;
    form2->addRow(tr("Point:"), pointRow);
    form2->addRow(tr("Range:"), range);
    m_scaleBox = new QComboBox(body);
    m_scaleBox->addItem(tr("Linear"));
    m_scaleBox->addItem(tr("Logarithmic"));
    form2->addRow(tr("Scale:"), m_scaleBox);
    m_unit = numberBox(body, 1e-12, 1e300);
    m_unit->setToolTip(tr("Opacity 1 absorbs 63% of the light over this distance (data units)"));
    form2->addRow(tr("Unit distance:"), m_unit);
    auto* presetRow = new QHBoxLayout;
    m_presetBox = new QComboBox(body);
    m_presetBox->addItem(tr("Choose a preset..."));
    m_presetBox->addItems(presetNames());
    auto* import = new QPushButton(tr("ParaView preset..."), body);
    presetRow->addWidget(m_presetBox, 1);
    form2->addRow(tr("Colours:"), presetRow);
    auto* importRow = new QHBoxLayout;
    auto* importCt = new QPushButton(tr("VisIt table..."), body);
    importCt->setToolTip(tr("Take the colours of a VisIt colour table (.ct)"));
    importRow->addWidget(import);
    importRow->addWidget(importCt);
    form2->addRow(tr("Import:"), importRow);
    layout->addLayout(form2);
    setWidget(body);

    connect(m_scene, &TfCurveScene::changed, this, [this] {
        m_lastKey = m_dragging ? 100 + m_dragCount : 0; // a drag's moves merge into one undo step
        emitChanged();
        syncPointBoxes();
    });
    connect(m_scene, &QGraphicsScene::selectionChanged, this, &TransferFunctionDock::syncPointBoxes);
    const auto movePoint = [this](int key) {
        const int index = m_scene->selectedOpacityPoint();
        if (m_updating || index < 0) return;
        m_lastKey = key; // typing into one box merges into one undo step
        m_scene->moveOpacityPoint(index, m_tf.normalize(m_pointValue->value()), m_pointOpacity->value());
        // Moving past a neighbour re-sorts the points; the one moved stays selected.
    };
    connect(m_pointValue, &QDoubleSpinBox::valueChanged, this, [movePoint] { movePoint(4); });
    connect(m_pointOpacity, &QDoubleSpinBox::valueChanged, this, [movePoint] { movePoint(5); });
    connect(m_fieldBox, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (!m_updating && i >= 0) selectField(i);
    });
    connect(m_min, &QDoubleSpinBox::valueChanged, this, [this] {
        m_lastKey = 1;
        edited();
    });
    connect(m_max, &QDoubleSpinBox::valueChanged, this, [this] {
        m_lastKey = 2;
        edited();
    });
    connect(m_unit, &QDoubleSpinBox::valueChanged, this, [this] {
        m_lastKey = 3;
        edited();
    });
    connect(m_scaleBox, &QComboBox::currentIndexChanged, this, [this] {
        m_lastKey = 0;
        edited();
    });
    connect(m_resetRange, &QPushButton::clicked, this, [this] {
        m_lastKey = 0;
        resetRange();
        syncControls();
        emitChanged();
    });
    connect(m_presetBox, &QComboBox::activated, this, [this](int i) {
        if (i > 0) applyPreset(i - 1);
        m_presetBox->setCurrentIndex(0);
    });
    connect(import, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Import ParaView preset"), QString(),
                                                          tr("ParaView presets (*.json);;All files (*)"));
        if (!path.isEmpty()) importParaViewPreset(path);
    });
    connect(importCt, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Import VisIt colour table"), QString(),
                                                          tr("VisIt colour tables (*.ct);;All files (*)"));
        if (path.isEmpty()) return;
        QStringList warnings;
        if (importVisItColorTable(path, &warnings).isEmpty() && !warnings.isEmpty() && isVisible())
            QMessageBox::information(this, tr("Slabcast"), tr("Imported %1:\n%2").arg(path, warnings.join('\n')));
    });
    setEnabled(false);
    m_tf.colors = presets().front().colors;
    m_tf.opacities = {{0.0, 0.0}, {1.0, 1.0}};
    m_scene->setPoints(m_tf.colors, m_tf.opacities);
    syncPointBoxes();
}

TransferFunctionDock::~TransferFunctionDock() {
    // The scene is destroyed after the dock's widgets and signals its selection's end on its way: that must
    // not reach syncPointBoxes() (the point boxes are gone by then).
    disconnect(m_scene, nullptr, this, nullptr);
}

QStringList TransferFunctionDock::presetNames() {
    QStringList names;
    for (const Preset& p : presets()) names << tr(p.name);
    return names;
}

bool TransferFunctionDock::eventFilter(QObject* watched, QEvent* event) {
    // The viewport's own resize: the view's comes before the viewport has its new size, and fitting then
    // keeps the old size (issue 19, bug 11).
    if ((watched == m_view || watched == m_view->viewport()) &&
        (event->type() == QEvent::Resize || event->type() == QEvent::Show)) {
        m_view->fitInView(m_scene->sceneRect(), Qt::IgnoreAspectRatio);
        syncAxis();
    }
    if (watched == m_view->viewport()) {
        if (event->type() == QEvent::MouseButtonPress) {
            ++m_dragCount;
            m_dragging = true;
        } else if (event->type() == QEvent::MouseButtonRelease) {
            m_dragging = false;
        }
    }
    return QDockWidget::eventFilter(watched, event);
}

void TransferFunctionDock::setVolume(std::shared_ptr<const Volume> volume) {
    m_volume = std::move(volume);
    {
        const QSignalBlocker block(m_fieldBox);
        m_fieldBox->clear();
        if (m_volume)
            for (const Field& f : m_volume->fields) m_fieldBox->addItem(QString::fromStdString(f.name));
    }
    setEnabled(m_volume && !m_volume->fields.empty());
    if (!isEnabled()) {
        m_note->clear();
        return;
    }
    // The first field that varies: a constant one draws nothing (issue 20).
    m_field = int(defaultFieldIndex(*m_volume));
    {
        const QSignalBlocker block(m_fieldBox);
        m_fieldBox->setCurrentIndex(m_field);
    }
    m_lastKey = 0;
    m_tf = defaultTransferFunction(m_volume->fields[std::size_t(m_field)], m_volume->bounds());
    m_scene->setPoints(m_tf.colors, m_tf.opacities);
    syncControls();
    updateNote();
    Q_EMIT fieldChanged(m_field);
    emitChanged();
}

void TransferFunctionDock::updateNote() {
    if (!m_volume || std::size_t(m_field) >= m_volume->fields.size()) {
        m_note->clear();
        return;
    }
    const Field& f = m_volume->fields[std::size_t(m_field)];
    const FieldStats& st = f.stats;
    if (st.isConstant()) {
        m_note->setText(std::isfinite(st.min)
                            ? tr("Field %1 is constant (%2 everywhere): it draws nothing; choose another field.")
                                  .arg(QString::fromStdString(f.name))
                                  .arg(st.min)
                            : tr("Field %1 has no finite value: it draws nothing; choose another field.")
                                  .arg(QString::fromStdString(f.name)));
        return;
    }
    m_note->setText(tr("Default scale: %1").arg(QString::fromStdString(describeScale(st, defaultScale(st)))));
}

QString TransferFunctionDock::fieldNote() const {
    return m_note->text();
}

bool TransferFunctionDock::currentFieldIsConstant() const {
    return m_volume && std::size_t(m_field) < m_volume->fields.size() &&
           m_volume->fields[std::size_t(m_field)].stats.isConstant();
}

void TransferFunctionDock::selectField(int field) {
    if (!m_volume || field < 0 || std::size_t(field) >= m_volume->fields.size()) return;
    m_field = field;
    {
        const QSignalBlocker block(m_fieldBox);
        m_fieldBox->setCurrentIndex(field);
    }
    // A new field keeps the points and takes its own range (and scale).
    const TransferFunction d = defaultTransferFunction(m_volume->fields[std::size_t(field)], m_volume->bounds());
    m_tf.rangeMin = d.rangeMin;
    m_tf.rangeMax = d.rangeMax;
    m_tf.scale = d.scale;
    m_lastKey = 0;
    syncControls();
    updateNote();
    Q_EMIT fieldChanged(field);
    emitChanged();
}

void TransferFunctionDock::resetRange() {
    if (!m_volume || m_volume->fields.empty()) return;
    const FieldStats& st = m_volume->fields[std::size_t(m_field)].stats;
    if (!std::isfinite(st.min)) return;
    m_tf.rangeMin = m_tf.scale == ScalarScale::Log && st.minPositive > 0.0 ? st.minPositive : st.min;
    m_tf.rangeMax = st.max;
}

void TransferFunctionDock::syncControls() {
    m_updating = true;
    const QSignalBlocker a(m_min), b(m_max), c(m_scaleBox), d(m_unit);
    m_min->setValue(m_tf.rangeMin);
    m_max->setValue(m_tf.rangeMax);
    m_scaleBox->setCurrentIndex(m_tf.scale == ScalarScale::Log ? 1 : 0);
    m_unit->setValue(m_tf.unitDistance);
    m_updating = false;
    updateHistogram();
    syncAxis();
    syncPointBoxes();
}

void TransferFunctionDock::syncAxis() {
    // t = 0 and t = 1 of the curve, in the axis' pixels.
    const auto at = [this](double t) {
        const QPoint inView = m_view->mapFromScene(QPointF(t * TfCurveScene::kWidth, 0.0));
        return m_view->viewport()->mapTo(this, inView).x() - m_axis->mapTo(this, QPoint(0, 0)).x();
    };
    m_axis->setEnds(at(0.0), at(1.0));
    m_axis->setRange(m_tf.rangeMin, m_tf.rangeMax, m_tf.scale);
}

double TransferFunctionDock::valueAt(double t) const {
    if (m_tf.scale == ScalarScale::Log && m_tf.rangeMin > 0.0 && m_tf.rangeMax > 0.0)
        return std::pow(10.0, std::log10(m_tf.rangeMin) + t * (std::log10(m_tf.rangeMax) - std::log10(m_tf.rangeMin)));
    return m_tf.rangeMin + t * (m_tf.rangeMax - m_tf.rangeMin);
}

void TransferFunctionDock::syncPointBoxes() {
    const int index = m_scene->selectedOpacityPoint();
    m_pointValue->setEnabled(index >= 0);
    m_pointOpacity->setEnabled(index >= 0);
    if (index < 0) return;
    const OpacityPoint p = m_scene->opacityPoints()[std::size_t(index)];
    m_updating = true;
    const QSignalBlocker a(m_pointValue), b(m_pointOpacity);
    m_pointValue->setValue(valueAt(p.t));
    m_pointOpacity->setValue(p.opacity);
    m_updating = false;
}

void TransferFunctionDock::updateHistogram() {
    std::vector<TfCurveScene::Bar> bars;
    if (m_volume && !m_volume->fields.empty()) {
        const FieldStats& st = m_volume->fields[std::size_t(m_field)].stats;
        const bool log = m_tf.scale == ScalarScale::Log;
        const std::vector<std::uint64_t>& counts = log ? st.logHistogram : st.linearHistogram;
        const double lo = log ? std::log10(st.minPositive) : st.min;
        const double hi = log ? std::log10(st.max) : st.max;
        std::uint64_t top = 0;
        for (std::uint64_t c : counts) top = std::max(top, c);
        if (!counts.empty() && top > 0 && std::isfinite(lo) && std::isfinite(hi)) {
            const double width = (hi - lo) / double(counts.size());
            auto value = [&](double x) { return log ? std::pow(10.0, x) : x; };
            for (std::size_t i = 0; i < counts.size(); ++i) {
                // Bars sit where their values map under the current range, so they line up with the curve.
                const double t0 = m_tf.normalize(value(lo + double(i) * width));
                const double t1 = m_tf.normalize(value(lo + double(i + 1) * width));
                bars.push_back({t0, std::max(t1, t0 + 1.0 / 1024.0),
                                std::log1p(double(counts[i])) / std::log1p(double(top))});
            }
        }
    }
    m_scene->setHistogram(bars);
}

void TransferFunctionDock::edited() {
    if (m_updating) return;
    const bool log = m_scaleBox->currentIndex() == 1;
    const bool scaleChanged = log != (m_tf.scale == ScalarScale::Log);
    m_tf.scale = log ? ScalarScale::Log : ScalarScale::Linear;
    m_tf.rangeMin = m_min->value();
    m_tf.rangeMax = m_max->value();
    m_tf.unitDistance = m_unit->value();
    if (m_tf.rangeMin > m_tf.rangeMax) std::swap(m_tf.rangeMin, m_tf.rangeMax);
    if (log && !(m_tf.rangeMin > 0.0)) {
        // A log scale needs a positive minimum: the smallest positive value, or a millionth of the maximum.
        const double mp = m_volume && !m_volume->fields.empty() ? m_volume->fields[std::size_t(m_field)].stats.minPositive : 0.0;
        m_tf.rangeMin = mp > 0.0 ? mp : (m_tf.rangeMax > 0.0 ? m_tf.rangeMax * 1e-6 : 1e-6);
        if (m_tf.rangeMax < m_tf.rangeMin) m_tf.rangeMax = m_tf.rangeMin * 10.0;
    }
    if (scaleChanged || m_tf.rangeMin != m_min->value() || m_tf.rangeMax != m_max->value()) syncControls();
    else updateHistogram();
    emitChanged();
}

TransferFunction TransferFunctionDock::transferFunction() const {
    TransferFunction tf = m_tf;
    tf.colors = m_scene->colorPoints();
    tf.opacities = m_scene->opacityPoints();
    return tf;
}

void TransferFunctionDock::applyTransferFunction(const TransferFunction& tf) {
    tf.validate();
    m_lastKey = 0;
    m_tf = tf;
    m_scene->setPoints(tf.colors, tf.opacities);
    syncControls();
    emitChanged();
}

void TransferFunctionDock::applyPreset(int index) {
    if (index < 0 || std::size_t(index) >= presets().size()) return;
    TransferFunction tf = transferFunction();
    tf.colors = presets()[std::size_t(index)].colors;
    tf.name = presets()[std::size_t(index)].name;
    applyTransferFunction(tf);
}

QString TransferFunctionDock::importParaViewPreset(const QString& path) {
    try {
        const ImportedTransferFunction in = readParaViewPreset(path.toStdString());
        TransferFunction tf = in.tf;
        if (!(tf.unitDistance > 0.0) || tf.unitDistance == 1.0) tf.unitDistance = m_tf.unitDistance;
        applyTransferFunction(tf);
        return {};
    } catch (const std::exception& e) {
        const QString message = QString::fromStdString(e.what());
        if (isVisible())
            QMessageBox::warning(this, tr("Slabcast"), tr("Cannot import %1:\n%2").arg(path, message));
        return message;
    }
}

QString TransferFunctionDock::importVisItColorTable(const QString& path, QStringList* warnings) {
    try {
        const VisItColorTable table = readVisItColorTable(path.toStdString());
        TransferFunction tf = transferFunction();
        tf.colors = table.colors;
        tf.name = QFileInfo(path).completeBaseName().toStdString();
        applyTransferFunction(tf);
        if (warnings)
            for (const std::string& w : table.warnings) *warnings << QString::fromStdString(w);
        return {};
    } catch (const std::exception& e) {
        const QString message = QString::fromStdString(e.what());
        if (isVisible())
            QMessageBox::warning(this, tr("Slabcast"), tr("Cannot import %1:\n%2").arg(path, message));
        return message;
    }
}

void TransferFunctionDock::emitChanged() {
    const TransferFunction tf = transferFunction();
    try {
        tf.validate();
    } catch (const Error&) {
        return; // the controls keep to valid values; nothing half-edited reaches the viewport
    }
    Q_EMIT transferFunctionChanged(tf);
}

} // namespace slabcast
