// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <QDoubleSpinBox>

#include <cmath>

namespace slabcast {

/// A spin box for data values of any magnitude (an Enzo density of 1e-27 as well as 2.7e9): shown and typed
/// in %g notation with 6 significant digits, stepped by a tenth of the value's magnitude. QDoubleSpinBox
/// rounds to its decimals, so it keeps all of them; its width follows the short text, not 300 digits.
class ScientificSpinBox : public QDoubleSpinBox {
  public:
    explicit ScientificSpinBox(QWidget* parent = nullptr) : QDoubleSpinBox(parent) {
        setDecimals(323);
        setKeyboardTracking(false);
    }

    /// %g with 6 digits; with decimals set explicitly (fewer than the 323 kept by default), fixed notation with
    /// that many decimals, so that coordinates far from the origin (1e6 + 1e-3) still show their digits.
    QString textFromValue(double value) const override {
        return decimals() < 323 ? QString::number(value, 'f', decimals()) : QString::number(value, 'g', 6);
    }
    double valueFromText(const QString& text) const override { return text.toDouble(); }
    QValidator::State validate(QString& text, int&) const override {
        bool ok = false;
        text.toDouble(&ok);
        if (ok) return QValidator::Acceptable;
        // A number being typed: "-", "1e", "1.5e-".
        return text.isEmpty() || text.endsWith('e') || text.endsWith('E') || text.endsWith('-') || text.endsWith('+') ||
                       text.endsWith('.')
                   ? QValidator::Intermediate
                   : QValidator::Invalid;
    }
    void stepBy(int steps) override {
        const double v = value();
        const double magnitude = v == 0.0 ? 1.0 : std::pow(10.0, std::floor(std::log10(std::abs(v))));
        setValue(v + steps * magnitude / 10.0);
    }
    QSize minimumSizeHint() const override { return {90, QDoubleSpinBox::minimumSizeHint().height()}; }
    QSize sizeHint() const override { return {110, QDoubleSpinBox::sizeHint().height()}; }
};

} // namespace slabcast
