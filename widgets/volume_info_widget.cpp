// SPDX-License-Identifier: BSD-3-Clause
#include "volume_info_widget.h"

#include "data/volume.h"
#include "data/volume_summary.h"

#include <QFontDatabase>
#include <QLabel>
#include <QPlainTextEdit>
#include <QVBoxLayout>

namespace slabcast {

VolumeInfoWidget::VolumeInfoWidget(QWidget* parent)
    : QWidget(parent), m_title(new QLabel(this)), m_summary(new QPlainTextEdit(this)) {
    auto* layout = new QVBoxLayout(this);
    QFont titleFont = m_title->font();
    titleFont.setPointSizeF(titleFont.pointSizeF() * 1.4);
    titleFont.setBold(true);
    m_title->setFont(titleFont);
    m_summary->setReadOnly(true);
    m_summary->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    m_summary->setLineWrapMode(QPlainTextEdit::NoWrap);
    layout->addWidget(m_title);
    layout->addWidget(m_summary, 1);
}

void VolumeInfoWidget::setVolume(const QString& title, const Volume& volume) {
    m_title->setText(title);
    m_summary->setPlainText(QString::fromStdString(describeVolume(volume)));
}

void VolumeInfoWidget::setMessage(const QString& message) {
    m_title->setText(QString());
    m_summary->setPlainText(message);
}

QString VolumeInfoWidget::summaryText() const { return m_summary->toPlainText(); }

} // namespace slabcast
