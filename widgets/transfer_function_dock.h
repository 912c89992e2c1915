// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/transfer_function.h"

#include <QDockWidget>
#include <QMetaType>

#include <memory>

class QComboBox;
class QDoubleSpinBox;
class QGraphicsView;
class QLabel;
class QPushButton;

namespace slabcast {

class ValueAxis;

class TfCurveScene;

/// The "Transfer function" dock: field selector, a curve editor over the field's histogram (log counts),
/// the data range (typed, or reset to the data), linear or log scale, opacity unit distance, built-in
/// presets and import of ParaView JSON presets. Every edit emits transferFunctionChanged() with a valid
/// transfer function.
class TransferFunctionDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit TransferFunctionDock(QWidget* parent = nullptr);
    ~TransferFunctionDock() override;

    /// A new data set: lists its fields, selects the first that varies (defaultFieldIndex), and resets the
    /// transfer function to its default (defaultTransferFunction). Emits fieldChanged() and
    /// transferFunctionChanged(). Null clears the dock.
    void setVolume(std::shared_ptr<const Volume> volume);
    /// The transfer function as edited (always valid).
    TransferFunction transferFunction() const;
    /// Replaces the whole transfer function (an import, a test); emits transferFunctionChanged().
    /// Throws RangeError as TransferFunction::validate().
    void applyTransferFunction(const TransferFunction& tf);
    int currentField() const { return m_field; }
    /// What the dock says about the current field under the selector: the scale the default chose and why
    /// ("Default scale: log (...)"), or that the field is constant and draws nothing.
    QString fieldNote() const;
    /// True when the current field's finite values do not vary (the note warns).
    bool currentFieldIsConstant() const;
    /// Selects field `field` (as the field selector does): keeps the points, takes the field's range.
    /// Ignored when out of range.
    void setCurrentField(int field) { selectField(field); }
    /// What the last emitted change came from, for merging undo steps: 1 range minimum, 2 range maximum,
    /// 3 unit distance (spin-box edits), 100 + n the n-th drag in the curve editor, 0 anything else.
    int lastEditKey() const { return m_lastKey; }

    /// The names of the built-in presets; applyPreset(i) replaces the colour points by preset i's.
    static QStringList presetNames();
    void applyPreset(int index);
    /// Reads a ParaView preset file and applies it; errors (naming the file) go to a message box when the
    /// dock is visible, and are returned; empty on success.
    QString importParaViewPreset(const QString& path);
    /// Reads a VisIt colour table (.ct) and replaces the colour points by its colours (opacity, range and
    /// scale stay). Errors (naming the file and line) go to a message box when the dock is visible, and
    /// are returned; empty on success. Warnings go to the dock's tooltip-free status: the returned list.
    QString importVisItColorTable(const QString& path, QStringList* warnings = nullptr);

    TfCurveScene* scene() const { return m_scene; }

    QGraphicsView* curveView() const { return m_view; }
    ValueAxis* valueAxis() const { return m_axis; }
    /// The selected opacity point's value and opacity (enabled when exactly one is selected).
    QDoubleSpinBox* pointValueSpinBox() const { return m_pointValue; }
    QDoubleSpinBox* pointOpacitySpinBox() const { return m_pointOpacity; }
    QComboBox* fieldComboBox() const { return m_fieldBox; }
    QDoubleSpinBox* rangeMinSpinBox() const { return m_min; }
    QDoubleSpinBox* rangeMaxSpinBox() const { return m_max; }
    QComboBox* scaleComboBox() const { return m_scaleBox; }
    QDoubleSpinBox* unitDistanceSpinBox() const { return m_unit; }
    QPushButton* resetRangeButton() const { return m_resetRange; }

  Q_SIGNALS:
    void transferFunctionChanged(const slabcast::TransferFunction& tf);
    /// The user picked another field (index into the volume's fields).
    void fieldChanged(int field);

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

  private:
    void selectField(int field);
    void updateNote();
    void resetRange();
    void syncControls();
    /// The value axis under the curve and the selected point's boxes, from m_tf and the scene.
    void syncAxis();
    void syncPointBoxes();
    /// The data value at normalized t of m_tf's range (the inverse of TransferFunction::normalize).
    double valueAt(double t) const;
    void updateHistogram();
    void edited();
    void emitChanged();

    std::shared_ptr<const Volume> m_volume;
    int m_field = 0;
    TransferFunction m_tf; ///< range, scale, unit distance, name; the points live in the scene
    TfCurveScene* m_scene;
    QGraphicsView* m_view;
    ValueAxis* m_axis;
    QDoubleSpinBox* m_pointValue;
    QDoubleSpinBox* m_pointOpacity;
    QComboBox* m_fieldBox;
    QLabel* m_note;
    QDoubleSpinBox* m_min;
    QDoubleSpinBox* m_max;
    QComboBox* m_scaleBox;
    QDoubleSpinBox* m_unit;
    QComboBox* m_presetBox;
    QPushButton* m_resetRange;
    bool m_updating = false;
    int m_lastKey = 0;
    int m_dragCount = 0;
    bool m_dragging = false;
};

} // namespace slabcast

Q_DECLARE_METATYPE(slabcast::TransferFunction)
