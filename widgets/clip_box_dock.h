// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

#include <QDockWidget>
#include <QMetaType>

#include <array>
#include <optional>

class QCheckBox;
class QDoubleSpinBox;
class QSlider;
class QPushButton;

namespace slabcast {

/// The "Clip box" dock: enable, six bounds in absolute data coordinates (each spin box's range is the
/// data's extent along its axis), reset to the data bounds. Points outside the box are not drawn; the
/// viewport draws the box as a wireframe.
class ClipBoxDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit ClipBoxDock(QWidget* parent = nullptr);

    /// The data's bounds (absolute data coordinates): sets the spin boxes' ranges and resets the box to
    /// them. An empty box disables the dock.
    void setDataBounds(const Bounds& bounds);
    /// The box when enabled, nullopt otherwise. Always min <= max per axis.
    std::optional<Bounds> clipBox() const;
    /// Shows `box` (nullopt: clipping off, the bounds kept), clamped to the data's bounds, and emits
    /// clipBoxChanged() (undo/redo, sessions). Ignored before setDataBounds().
    void setClipBox(const std::optional<Bounds>& box);
    /// What the last emitted change came from: 1..6 bound spin box index + 1 (edits of one box merge into
    /// one undo step), 0 for anything else (enable, reset, setClipBox).
    int lastEditKey() const { return m_lastKey; }

    /// Spin box of bound `index`: 0..2 the minimum x, y, z, 3..5 the maximum.
    QDoubleSpinBox* boundSpinBox(int index) const { return m_bounds.at(std::size_t(index)); }
    /// The slider of bound `index` (as boundSpinBox), 0..kSliderSteps over the data's extent on that axis.
    QSlider* boundSlider(int index) const { return m_sliders.at(std::size_t(index)); }
    static constexpr int kSliderSteps = 1000;
    QCheckBox* enableCheckBox() const { return m_enable; }
    QPushButton* resetButton() const { return m_reset; }

  Q_SIGNALS:
    /// The box was enabled, disabled or edited.
    void clipBoxChanged(std::optional<slabcast::Bounds> box);

  private:
    /// The spin boxes, sliders and exact bounds set to the data's bounds (the tick unchanged).
    void fillBounds();
    void boundEdited(int index);
    void emitChanged();
    Bounds m_data;
    /// The bounds exactly (min x, y, z, max x, y, z): the spin boxes show them rounded to their decimals, and
    /// a value set from the data or a session must not lose its last digits (the data's own bounds would
    /// drop the points on the upper faces). A spin box edited by hand takes its shown value.
    std::array<double, 6> m_exact{};
    QCheckBox* m_enable;
    std::array<QDoubleSpinBox*, 6> m_bounds{};
    std::array<QSlider*, 6> m_sliders{}; ///< the same bounds, 0..1000 over the data's extent
    void syncSliders();
    QPushButton* m_reset;
    bool m_updating = false;
    int m_lastKey = 0;
};

} // namespace slabcast

Q_DECLARE_METATYPE(std::optional<slabcast::Bounds>)
