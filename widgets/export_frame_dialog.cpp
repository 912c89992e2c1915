// SPDX-License-Identifier: BSD-3-Clause
#include "export_frame_dialog.h"

#include "data/error.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <string>

namespace slabcast {
namespace {

constexpr ExrCompression kCompressions[] = {ExrCompression::None, ExrCompression::Rle,  ExrCompression::Zips,
                                            ExrCompression::Zip,  ExrCompression::Piz,  ExrCompression::Pxr24,
                                            ExrCompression::B44,  ExrCompression::B44a, ExrCompression::Dwaa,
                                            ExrCompression::Dwab};

QString compressionLabel(ExrCompression c) {
    const QString name = QString::fromLatin1(exrCompressionName(c));
    switch (c) {
    case ExrCompression::None:
    case ExrCompression::Rle:
    case ExrCompression::Zips:
    case ExrCompression::Zip:
    case ExrCompression::Piz: return ExportFrameDialog::tr("%1 (lossless)").arg(name);
    case ExrCompression::Pxr24: return ExportFrameDialog::tr("%1 (floats rounded to 24 bits)").arg(name);
    default: return ExportFrameDialog::tr("%1 (lossy)").arg(name);
    }
}

} // namespace

ExrWriteOptions ExportRequest::exrOptions() const {
    ExrWriteOptions o;
    o.pixelType = pixelType;
    o.compression = compression;
    o.tiled = tiledFile;
    return o;
}

ExportFrameDialog::ExportFrameDialog(QWidget* parent) : QDialog(parent) {
    setWindowTitle(tr("Export Frame"));
    auto* form = new QFormLayout;

    m_width = new QSpinBox;
    m_height = new QSpinBox;
    for (QSpinBox* s : {m_width, m_height}) {
        s->setRange(1, kMaxSide);
        s->setSuffix(tr(" px"));
        s->setGroupSeparatorShown(true);
    }
    m_width->setValue(1024);
    m_height->setValue(768);
    m_lockAspect = new QCheckBox(tr("Lock aspect"));
    auto* sizeRow = new QHBoxLayout;
    sizeRow->addWidget(m_width);
    sizeRow->addWidget(new QLabel(QStringLiteral("\u00d7")));
    sizeRow->addWidget(m_height);
    sizeRow->addWidget(m_lockAspect);
    form->addRow(tr("Size:"), sizeRow);
    m_sizeNote = new QLabel;
    m_sizeNote->setWordWrap(true);
    form->addRow(QString(), m_sizeNote);

    m_pixelType = new QComboBox;
    m_pixelType->addItem(tr("half (16-bit float)"), int(ExrPixelType::Half));
    m_pixelType->addItem(tr("float (32-bit)"), int(ExrPixelType::Float));
    form->addRow(tr("Pixels:"), m_pixelType);

    m_compression = new QComboBox;
    for (ExrCompression c : kCompressions)
        m_compression->addItem(compressionLabel(c), int(c));
    m_compression->setCurrentIndex(m_compression->findData(int(ExrCompression::Zip)));
    form->addRow(tr("Compression:"), m_compression);
    m_tiledFile = new QCheckBox(tr("Tiled file (64 \u00d7 64 tiles)"));
    form->addRow(QString(), m_tiledFile);

    m_level = new QComboBox;
    form->addRow(tr("Level:"), m_level);
    setLevels({});

    m_compositor = new QComboBox;
    m_compositor->addItem(tr("CPU"), int(ExportCompositor::Cpu));
    m_compositor->addItem(tr("OpenGL (offscreen)"), int(ExportCompositor::Gl));
    form->addRow(tr("Compositor:"), m_compositor);

    m_path = new QLineEdit;
    m_path->setPlaceholderText(tr("frame.exr"));
    auto* browseButton = new QPushButton(tr("Browse\u2026"));
    auto* pathRow = new QHBoxLayout;
    pathRow->addWidget(m_path, 1);
    pathRow->addWidget(browseButton);
    form->addRow(tr("File:"), pathRow);

    m_buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    m_buttons->button(QDialogButtonBox::Ok)->setText(tr("Export"));
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(m_buttons);

    connect(m_width, &QSpinBox::valueChanged, this, [this] { sideChanged(true); });
    connect(m_height, &QSpinBox::valueChanged, this, [this] { sideChanged(false); });
    connect(m_lockAspect, &QCheckBox::toggled, this, &ExportFrameDialog::lockToggled);
    connect(m_pixelType, &QComboBox::currentIndexChanged, this, &ExportFrameDialog::updateState);
    connect(m_path, &QLineEdit::textChanged, this, &ExportFrameDialog::updateState);
    connect(browseButton, &QPushButton::clicked, this, &ExportFrameDialog::browse);
    connect(m_buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(m_buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    updateState();
}

QPushButton* ExportFrameDialog::okButton() const { return m_buttons->button(QDialogButtonBox::Ok); }

void ExportFrameDialog::setLevels(const std::vector<std::size_t>& pointsPerLevel, int current) {
    const int count = std::max<int>(1, int(pointsPerLevel.size()));
    if (current < 0 || current >= count)
        throw RangeError("level " + std::to_string(current) + " outside [0, " + std::to_string(count) + ")");
    const QSignalBlocker block(m_level);
    m_level->clear();
    if (pointsPerLevel.empty()) m_level->addItem(tr("0 (finest)"), 0);
    for (std::size_t i = 0; i < pointsPerLevel.size(); ++i) {
        const QString points = QLocale().toString(qulonglong(pointsPerLevel[i]));
        m_level->addItem(i == 0 ? tr("0 (finest, %1 points)").arg(points)
                                : tr("%1 (%2 points)").arg(int(i)).arg(points),
                         int(i));
    }
    m_level->setCurrentIndex(current);
}

void ExportFrameDialog::setRequest(const ExportRequest& r) {
    if (r.width < 1 || r.width > kMaxSide || r.height < 1 || r.height > kMaxSide)
        throw RangeError("export size " + std::to_string(r.width) + "x" + std::to_string(r.height) +
                         " outside [1, 65536] per side");
    const int level = m_level->findData(r.level);
    if (level < 0)
        throw RangeError("level " + std::to_string(r.level) + " outside [0, " + std::to_string(m_level->count()) +
                         ")");
    {
        const QSignalBlocker bw(m_width), bh(m_height);
        m_width->setValue(r.width);
        m_height->setValue(r.height);
    }
    m_aspect = double(r.width) / double(r.height);
    m_pixelType->setCurrentIndex(m_pixelType->findData(int(r.pixelType)));
    m_compression->setCurrentIndex(m_compression->findData(int(r.compression)));
    m_tiledFile->setChecked(r.tiledFile);
    m_level->setCurrentIndex(level);
    m_compositor->setCurrentIndex(m_compositor->findData(int(r.compositor)));
    m_path->setText(QString::fromStdString(r.path.string()));
    m_tiling = r.tiling;
    updateState();
}

ExportRequest ExportFrameDialog::request() const {
    ExportRequest r;
    std::filesystem::path path = m_path->text().trimmed().toStdString();
    if (!path.empty() && !path.has_extension()) path += ".exr";
    r.path = path;
    r.width = m_width->value();
    r.height = m_height->value();
    r.pixelType = ExrPixelType(m_pixelType->currentData().toInt());
    r.compression = ExrCompression(m_compression->currentData().toInt());
    r.tiledFile = m_tiledFile->isChecked();
    r.level = m_level->currentData().toInt();
    r.compositor = ExportCompositor(m_compositor->currentData().toInt());
    r.tiling = m_tiling;
    return r;
}

void ExportFrameDialog::sideChanged(bool widthChanged) {
    if (m_lockAspect->isChecked()) {
        // Keep the ratio taken when the lock was turned on (not the rounded sides), so that stepping one
        // side up and down comes back to the same other side.
        if (widthChanged) {
            const QSignalBlocker block(m_height);
            m_height->setValue(std::clamp(int(std::lround(m_width->value() / m_aspect)), 1, kMaxSide));
        } else {
            const QSignalBlocker block(m_width);
            m_width->setValue(std::clamp(int(std::lround(m_height->value() * m_aspect)), 1, kMaxSide));
        }
    } else {
        m_aspect = double(m_width->value()) / double(m_height->value());
    }
    updateState();
}

void ExportFrameDialog::lockToggled(bool on) {
    if (on) m_aspect = double(m_width->value()) / double(m_height->value());
}

void ExportFrameDialog::browse() {
    const QString chosen =
        QFileDialog::getSaveFileName(this, tr("Export Frame"), m_path->text(), tr("OpenEXR images (*.exr)"));
    if (!chosen.isEmpty()) m_path->setText(chosen);
}

void ExportFrameDialog::updateState() {
    const double pixels = double(m_width->value()) * double(m_height->value());
    const int bytes = ExrPixelType(m_pixelType->currentData().toInt()) == ExrPixelType::Float ? 16 : 8;
    m_sizeNote->setText(tr("%1 megapixels, %2 MiB uncompressed; rendered in tiles and streamed to the file")
                            .arg(pixels / 1e6, 0, 'f', 1)
                            .arg(pixels * bytes / double(1 << 20), 0, 'f', 0));
    okButton()->setEnabled(!m_path->text().trimmed().isEmpty());
}

} // namespace slabcast
