// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "pipeline/frame_pipeline.h"

#include <QDockWidget>

#include <cstdint>
#include <deque>

class QLabel;

namespace slabcast {

/// The "Stats" dock: the last frame's level, points, slabs, triangles drawn and culled, the time of each
/// pipeline stage, frames per second, the memory of the data shown, and a plot of recent frame times.
class StatsDock : public QDockWidget {
    Q_OBJECT
  public:
    static constexpr std::size_t kHistory = 120; ///< frames the plot keeps

    explicit StatsDock(QWidget* parent = nullptr);

    /// One frame's numbers: `level` drawn (0 = finest), its stats, and the wall time of the whole frame
    /// (pipeline, compositing and display) in seconds.
    void addFrame(int level, const FrameStats& stats, double seconds);
    /// Recent frame times in seconds, oldest first (at most kHistory).
    const std::deque<double>& frameTimes() const { return m_times; }
    /// The memory the data shown holds, in bytes (the sum of its levels' Volume::memoryBytes()); shown in
    /// the "memory" row (humanBytes), "-" before the first call.
    void setMemoryBytes(std::uint64_t bytes);
    /// The text of row `key` ("points", "slabs", "triangles", "culled", "transform", "slice", "mesh",
    /// "cull", "composite", "fps", "level", "memory"); empty for an unknown key.
    QString valueText(const QString& key) const;

  private:
    class Plot;
    QLabel* label(const QString& key) const;
    std::deque<double> m_times;
    Plot* m_plot;
    QWidget* m_body;
};

} // namespace slabcast
