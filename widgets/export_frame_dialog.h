// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "io/exr_writer.h"
#include "render/frame_export.h"

#include <QDialog>

#include <cstddef>
#include <filesystem>
#include <vector>

class QCheckBox;
class QComboBox;
class QDialogButtonBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;

namespace slabcast {

/// Which compositor renders an exported frame.
enum class ExportCompositor { Cpu, Gl };

/// What File > Export Frame asks for: a plain value, filled by ExportFrameDialog and run by FrameExportJob.
struct ExportRequest {
    std::filesystem::path path;  ///< the .exr file to write
    int width = 1024;            ///< pixels, [1, 65536]
    int height = 768;            ///< pixels, [1, 65536]
    ExrPixelType pixelType = ExrPixelType::Half;
    ExrCompression compression = ExrCompression::Zip;
    bool tiledFile = false;      ///< a tiled EXR file (64 x 64 tiles) instead of scanlines
    int level = 0;               ///< hierarchy level, 0 = finest
    ExportCompositor compositor = ExportCompositor::Cpu;
    FrameTiling tiling = {};     ///< band memory budget and tile side (not in the dialog; tests)

    /// The file options of this request (no attributes yet).
    ExrWriteOptions exrOptions() const;
};

/// File > Export Frame: size (with an aspect lock), half or float, compression, level, compositor and the
/// output path. Modal; read request() after exec() returns Accepted. The OK button is enabled only while a
/// path is given.
class ExportFrameDialog : public QDialog {
    Q_OBJECT
  public:
    static constexpr int kMaxSide = 65536;

    explicit ExportFrameDialog(QWidget* parent = nullptr);

    /// The hierarchy levels to offer, finest first, as their point counts; selects `current` (default 0,
    /// the finest). An empty list offers a single level 0. Throws RangeError when `current` is outside
    /// [0, levels).
    void setLevels(const std::vector<std::size_t>& pointsPerLevel, int current = 0);
    /// Sets every widget from `request` (the tiling is kept for request()). Throws RangeError for a side
    /// outside [1, 65536] or a level the combo does not offer.
    void setRequest(const ExportRequest& request);
    /// The widgets' values; a path without an extension gets ".exr".
    ExportRequest request() const;

    QSpinBox* widthSpinBox() const { return m_width; }
    QSpinBox* heightSpinBox() const { return m_height; }
    QCheckBox* lockAspectCheckBox() const { return m_lockAspect; }
    QComboBox* pixelTypeComboBox() const { return m_pixelType; }
    QComboBox* compressionComboBox() const { return m_compression; }
    QCheckBox* tiledFileCheckBox() const { return m_tiledFile; }
    QComboBox* levelComboBox() const { return m_level; }
    QComboBox* compositorComboBox() const { return m_compositor; }
    QLineEdit* pathLineEdit() const { return m_path; }
    QPushButton* okButton() const;

  private:
    void sideChanged(bool widthChanged);
    void lockToggled(bool on);
    void browse();
    void updateState();

    QSpinBox* m_width = nullptr;
    QSpinBox* m_height = nullptr;
    QCheckBox* m_lockAspect = nullptr;
    QComboBox* m_pixelType = nullptr;
    QComboBox* m_compression = nullptr;
    QCheckBox* m_tiledFile = nullptr;
    QComboBox* m_level = nullptr;
    QComboBox* m_compositor = nullptr;
    QLineEdit* m_path = nullptr;
    QLabel* m_sizeNote = nullptr;
    QDialogButtonBox* m_buttons = nullptr;
    double m_aspect = 4.0 / 3.0; ///< width / height kept while the lock is on
    FrameTiling m_tiling;
};

} // namespace slabcast
