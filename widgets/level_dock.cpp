// SPDX-License-Identifier: BSD-3-Clause
#include "level_dock.h"

#include "locale_numbers.h"

#include "data/error.h"

#include <QCheckBox>
#include <QFormLayout>
#include <QHeaderView>
#include <QLocale>
#include <QSpinBox>
#include <QTableWidget>
#include <QVBoxLayout>

#include <cmath>
#include <string>

namespace slabcast {

LevelDock::LevelDock(QWidget* parent) : QDockWidget(tr("Hierarchy levels"), parent) {
    setObjectName("LevelDock");
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    m_table = new QTableWidget(0, 4, body);
    m_table->setHorizontalHeaderLabels({tr("Level"), tr("Points"), tr("Frame time"), tr("Memory")});
    m_table->verticalHeader()->hide();
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_table->setSelectionMode(QAbstractItemView::SingleSelection);
    m_table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    // Every column as wide as its contents (the default dock width holds them for up to a billion points),
    // the last one stretched to the dock's edge.
    m_table->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    m_table->horizontalHeader()->setStretchLastSection(true);
    layout->addWidget(m_table);
    auto* form = new QFormLayout;
    m_auto = new QCheckBox(tr("Auto: coarser levels while navigating"), body);
    m_auto->setChecked(true);
    m_auto->setToolTip(tr("While you navigate, draw the finest level that meets the frame-time budget; "
                          "refine to the finest level once you stop."));
    form->addRow(m_auto);
    m_budget = new QSpinBox(body);
    m_budget->setRange(5, 2000);
    m_budget->setValue(33);
    m_budget->setSuffix(tr(" ms"));
    form->addRow(tr("Frame-time budget:"), m_budget);
    m_cap = new QSpinBox(body);
    m_cap->setRange(0, 64);
    m_cap->setValue(0);
    m_cap->setSpecialValueText(tr("finest"));
    m_cap->setToolTip(tr("Auto refines up to this level once you stop, and never draws a finer one "
                         "(0: the finest level)."));
    form->addRow(tr("Refine up to level:"), m_cap);
    m_reduce = new QCheckBox(tr("Lower resolution while navigating"), body);
    m_reduce->setChecked(true);
    m_reduce->setToolTip(tr("While you navigate, draw at a half, a quarter or an eighth of the resolution when "
                            "compositing at full resolution would not meet the budget; full resolution once you "
                            "stop."));
    form->addRow(m_reduce);
    layout->addLayout(form);
    setWidget(body);

    connect(m_auto, &QCheckBox::toggled, this, [this] {
        showChoice();
        Q_EMIT levelChoiceChanged();
    });
    connect(m_budget, &QSpinBox::valueChanged, this, [this] { Q_EMIT levelChoiceChanged(); });
    connect(m_cap, &QSpinBox::valueChanged, this, [this] { Q_EMIT levelChoiceChanged(); });
    connect(m_reduce, &QCheckBox::toggled, this, &LevelDock::reducedResolutionChanged);
    connect(m_table, &QTableWidget::cellClicked, this, [this](int row, int) {
        const int level = row - m_loading;
        if (level < 0) return; // still loading
        m_fixedLevel = m_requestedLevel = level;
        if (m_auto->isChecked()) m_auto->setChecked(false); // emits
        else Q_EMIT levelChoiceChanged();
    });
}

bool LevelDock::reducedResolution() const { return m_reduce->isChecked(); }

void LevelDock::setReducedResolution(bool on) { m_reduce->setChecked(on); }

void LevelDock::setLevels(const std::vector<std::size_t>& points, int loadingLevels) {
    setLevels(points, {}, loadingLevels);
}

void LevelDock::setLevels(const std::vector<std::size_t>& points, const std::vector<std::size_t>& memoryBytes,
                          int loadingLevels) {
    if (!memoryBytes.empty() && memoryBytes.size() != points.size())
        throw RangeError("LevelDock::setLevels: " + std::to_string(memoryBytes.size()) + " memory sizes for " +
                         std::to_string(points.size()) + " levels");
    m_points = points;
    m_memory = memoryBytes;
    m_seconds.assign(points.size(), std::nan(""));
    m_loading = std::max(0, loadingLevels);
    const int before = m_fixedLevel;
    m_fixedLevel = std::clamp(m_requestedLevel, 0, std::max(0, int(points.size()) - 1));
    rebuild();
    showChoice();
    if (m_fixedLevel != before && !m_auto->isChecked()) Q_EMIT levelChoiceChanged(); // the level asked for arrived
}

void LevelDock::showChoice() {
    const int row = m_fixedLevel + m_loading;
    if (m_auto->isChecked() || row >= m_table->rowCount()) m_table->clearSelection();
    else m_table->selectRow(row);
}

void LevelDock::setFrameTime(int level, double seconds) {
    if (level < 0 || level >= int(m_seconds.size())) return;
    m_seconds[std::size_t(level)] = seconds;
    if (auto* item = m_table->item(level + m_loading, 2))
        item->setText(millisecondsText(seconds));
}

void LevelDock::rebuild() {
    const QLocale locale;
    m_table->setRowCount(m_loading + int(m_points.size()));
    for (int row = 0; row < m_table->rowCount(); ++row) {
        const int level = row - m_loading;
        const bool loading = level < 0;
        auto set = [&](int column, const QString& text) {
            auto* item = new QTableWidgetItem(text);
            if (column > 0) item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
            if (loading) item->setFlags(item->flags() & ~Qt::ItemIsEnabled);
            m_table->setItem(row, column, item);
        };
        set(0, loading ? tr("loading...") : QString::number(level));
        set(1, loading ? QString() : locale.toString(qulonglong(m_points[std::size_t(level)])));
        const double s = loading ? std::nan("") : m_seconds[std::size_t(level)];
        set(2, std::isfinite(s) ? millisecondsText(s, locale) : QString());
        set(3, loading || m_memory.empty() ? QString() : bytesText(m_memory[std::size_t(level)], locale));
    }
}

bool LevelDock::autoLevel() const { return m_auto->isChecked(); }

double LevelDock::budgetSeconds() const { return m_budget->value() / 1000.0; }

int LevelDock::refineCap() const { return m_cap->value(); }

void LevelDock::setRefineCap(int level) { m_cap->setValue(level); }

void LevelDock::setAutoLevel(bool on) { m_auto->setChecked(on); }

void LevelDock::setFixedLevel(int level) {
    if (level < 0) return;
    m_requestedLevel = level;
    m_fixedLevel = std::min(level, std::max(0, int(m_points.size()) - 1));
    if (m_auto->isChecked()) m_auto->setChecked(false); // emits
    else Q_EMIT levelChoiceChanged();
    showChoice();
}

void LevelDock::setBudgetMilliseconds(int ms) { m_budget->setValue(ms); }

} // namespace slabcast
