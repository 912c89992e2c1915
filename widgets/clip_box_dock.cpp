// SPDX-License-Identifier: BSD-3-Clause
#include "clip_box_dock.h"

#include "scientific_spin_box.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace slabcast {

ClipBoxDock::ClipBoxDock(QWidget* parent) : QDockWidget(tr("Clip box"), parent) {
    setObjectName("ClipBoxDock");
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    m_enable = new QCheckBox(tr("Clip to box"), body);
    layout->addWidget(m_enable);
    auto* grid = new QGridLayout;
    grid->addWidget(new QLabel(tr("Minimum"), body), 0, 1);
    grid->addWidget(new QLabel(tr("Maximum"), body), 0, 2);
    const QString axes[3] = {tr("x"), tr("y"), tr("z")};
    for (int i = 0; i < 6; ++i) {
        auto* spin = new ScientificSpinBox(body); // coordinates of any magnitude (1e-3 spacing at 1e6, ...)
        spin->setRange(-1e300, 1e300);
        m_bounds[std::size_t(i)] = spin;
        grid->addWidget(spin, 1 + i % 3, 1 + i / 3);
        connect(spin, &QDoubleSpinBox::valueChanged, this, [this, i] { boundEdited(i); });
    }
    for (int a = 0; a < 3; ++a) grid->addWidget(new QLabel(axes[a], body), 1 + a, 0);
    // Sliders for dragging the bounds, under the spin boxes: the spin boxes hold the value, the sliders follow.
    for (int i = 0; i < 6; ++i) {
        auto* slider = new QSlider(Qt::Horizontal, body);
        slider->setRange(0, kSliderSteps);
        m_sliders[std::size_t(i)] = slider;
        grid->addWidget(slider, 4 + i % 3, 1 + i / 3);
        connect(slider, &QSlider::valueChanged, this, [this, i](int step) {
            if (m_updating) return;
            const int axis = i % 3;
            const double lo = m_data.min[axis], hi = m_data.max[axis];
            m_bounds[std::size_t(i)]->setValue(lo + (hi - lo) * step / kSliderSteps);
        });
    }
    for (int a = 0; a < 3; ++a) grid->addWidget(new QLabel(axes[a], body), 4 + a, 0);
    layout->addLayout(grid);
    m_reset = new QPushButton(tr("Reset to data bounds"), body);
    layout->addWidget(m_reset);
    layout->addStretch(1);
    setWidget(body);
    connect(m_enable, &QCheckBox::toggled, this, [this] {
        m_lastKey = 0;
        emitChanged();
    });
    connect(m_reset, &QPushButton::clicked, this, [this] {
        fillBounds();
        m_lastKey = 0;
        emitChanged();
    });
    setEnabled(false);
}

void ClipBoxDock::setDataBounds(const Bounds& bounds) {
    {
        // Other data: a box of the data before does not apply (the viewport drops it too).
        const QSignalBlocker block(m_enable);
        m_enable->setChecked(false);
    }
    m_data = bounds;
    setEnabled(!bounds.isEmpty());
    fillBounds();
}

void ClipBoxDock::fillBounds() {
    const Bounds& bounds = m_data;
    if (bounds.isEmpty()) return;
    m_updating = true;
    for (int i = 0; i < 6; ++i) {
        const int axis = i % 3;
        const double lo = bounds.min[axis], hi = bounds.max[axis];
        const double extent = hi - lo;
        // Enough decimals for a thousandth of the extent.
        const int decimals = extent > 0.0 ? std::clamp(3 - int(std::floor(std::log10(extent))), 0, 10) : 4;
        QDoubleSpinBox* spin = m_bounds[std::size_t(i)];
        const QSignalBlocker block(spin);
        spin->setDecimals(decimals);
        spin->setRange(lo, hi);
        spin->setSingleStep(extent > 0.0 ? extent / 100.0 : 1.0);
        spin->setValue(i < 3 ? lo : hi);
        m_exact[std::size_t(i)] = i < 3 ? lo : hi;
    }
    syncSliders();
    m_updating = false;
}

std::optional<Bounds> ClipBoxDock::clipBox() const {
    if (!m_enable->isChecked() || m_data.isEmpty()) return std::nullopt;
    Bounds b;
    for (int a = 0; a < 3; ++a) {
        b.min[a] = m_exact[std::size_t(a)];
        b.max[a] = m_exact[std::size_t(a + 3)];
    }
    return b;
}

void ClipBoxDock::boundEdited(int index) {
    if (m_updating) return;
    // Keep min <= max: moving one bound past the other drags the other along.
    const int axis = index % 3;
    QDoubleSpinBox* lo = m_bounds[std::size_t(axis)];
    QDoubleSpinBox* hi = m_bounds[std::size_t(axis + 3)];
    m_exact[std::size_t(index)] = m_bounds[std::size_t(index)]->value();
    if (lo->value() > hi->value()) {
        const QSignalBlocker a(lo), b(hi);
        if (index < 3) hi->setValue(lo->value());
        else lo->setValue(hi->value());
        m_exact[std::size_t(index < 3 ? axis + 3 : axis)] = m_exact[std::size_t(index)];
    }
    m_lastKey = index + 1;
    syncSliders();
    if (m_enable->isChecked()) emitChanged();
}

void ClipBoxDock::syncSliders() {
    for (int i = 0; i < 6; ++i) {
        QSlider* slider = m_sliders[std::size_t(i)];
        if (!slider) continue;
        const int axis = i % 3;
        const double lo = m_data.min[axis], hi = m_data.max[axis];
        const double t = hi > lo ? (m_bounds[std::size_t(i)]->value() - lo) / (hi - lo) : 0.0;
        const QSignalBlocker block(slider);
        slider->setValue(int(std::lround(std::clamp(t, 0.0, 1.0) * kSliderSteps)));
    }
}

void ClipBoxDock::setClipBox(const std::optional<Bounds>& box) {
    if (m_data.isEmpty()) return;
    m_updating = true;
    {
        const QSignalBlocker block(m_enable);
        m_enable->setChecked(box.has_value());
    }
    if (box) {
        for (int i = 0; i < 6; ++i) {
            QDoubleSpinBox* spin = m_bounds[std::size_t(i)];
            const QSignalBlocker block(spin);
            spin->setValue(i < 3 ? box->min[i] : box->max[i % 3]);
            m_exact[std::size_t(i)] = i < 3 ? box->min[i] : box->max[i % 3];
        }
    }
    syncSliders();
    m_updating = false;
    m_lastKey = 0;
    emitChanged();
}

void ClipBoxDock::emitChanged() { Q_EMIT clipBoxChanged(clipBox()); }

} // namespace slabcast
