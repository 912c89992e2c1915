// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <QWidget>

class QPlainTextEdit;
class QLabel;

namespace slabcast {

class Volume;

/// Shows what a volume holds (the same summary as `slabcast-cli info`): format, points, cells, fields with
/// ranges, bounds, spacing and memory. The workbench's Data dock.
class VolumeInfoWidget : public QWidget {
    Q_OBJECT
public:
    explicit VolumeInfoWidget(QWidget* parent = nullptr);

    /// Shows `volume`'s summary under `title` (e.g. the file name).
    void setVolume(const QString& title, const Volume& volume);
    /// Shows a message instead of a volume (loading, or an error).
    void setMessage(const QString& message);

    QString summaryText() const;

private:
    QLabel* m_title;
    QPlainTextEdit* m_summary;
};

} // namespace slabcast
