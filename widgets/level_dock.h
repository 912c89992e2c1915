// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/level_choice.h"

#include <QDockWidget>

#include <cstddef>
#include <vector>

class QCheckBox;
class QSpinBox;
class QTableWidget;

namespace slabcast {



/// The "Hierarchy levels" dock: each level with its points, last frame time and memory (levels still
/// loading shown as such), a fixed level or Auto (the default), the frame-time budget Auto keeps to while
/// the user navigates, and the finest level Auto refines to.
class LevelDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit LevelDock(QWidget* parent = nullptr);

    /// The levels present, finest first (points per level), and how many finer levels are still loading.
    void setLevels(const std::vector<std::size_t>& points, int loadingLevels = 0);
    /// As above, with each level's memory in bytes (Volume::memoryBytes(); same length as `points`, or
    /// empty for unknown) for the "Memory" column. Throws RangeError when the lengths differ.
    void setLevels(const std::vector<std::size_t>& points, const std::vector<std::size_t>& memoryBytes,
                   int loadingLevels = 0);
    /// The memory per level given to setLevels (empty when not given).
    const std::vector<std::size_t>& memoryBytes() const { return m_memory; }
    /// The last frame time of `level` (index into setLevels' list), in seconds; ignored when out of range.
    void setFrameTime(int level, double seconds);

    bool autoLevel() const;
    /// The level picked by hand (0 = finest), among the levels present; meaningful when autoLevel() is false.
    /// A level asked for that has not arrived yet (a session opened while its hierarchy builds or loads) is
    /// kept and taken as soon as setLevels() brings it.
    int fixedLevel() const { return m_fixedLevel; }
    /// Auto's frame-time budget in seconds (the spin box is in milliseconds, [5, 2000], default 33).
    double budgetSeconds() const;
    /// Auto refines up to this level once the user stops, and never draws a finer one (0 = the finest;
    /// the spin box "Refine up to level", [0, 64]).
    int refineCap() const;
    /// "Lower resolution while navigating" (default on): see Viewport::setReducedResolutionWhileNavigating.
    bool reducedResolution() const;
    void setReducedResolution(bool on);

    /// For tests and scripts: the same as the user checking Auto, picking a row, typing a budget.
    void setAutoLevel(bool on);
    void setFixedLevel(int level);
    void setBudgetMilliseconds(int ms);
    /// Values outside [0, 64] are clamped by the spin box.
    void setRefineCap(int level);

    QTableWidget* table() const { return m_table; }
    QCheckBox* autoCheckBox() const { return m_auto; }
    QSpinBox* budgetSpinBox() const { return m_budget; }
    QSpinBox* refineCapSpinBox() const { return m_cap; }
    QCheckBox* reducedResolutionCheckBox() const { return m_reduce; }

  Q_SIGNALS:
    /// Auto, the fixed level, the budget or the refinement cap changed.
    void levelChoiceChanged();
    void reducedResolutionChanged(bool on);

  private:
    void rebuild();
    /// The table's selection follows the choice: the fixed level's row, none under Auto.
    void showChoice();
    std::vector<std::size_t> m_points;
    std::vector<double> m_seconds;
    std::vector<std::size_t> m_memory;
    int m_loading = 0;
    int m_fixedLevel = 0;
    int m_requestedLevel = 0; ///< the level asked for, perhaps beyond the levels present so far
    QTableWidget* m_table;
    QCheckBox* m_auto;
    QSpinBox* m_budget;
    QSpinBox* m_cap;
    QCheckBox* m_reduce;
};

} // namespace slabcast
