// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "hierarchy/hierarchy.h"

#include <QFutureWatcher>
#include <QMainWindow>

#include <functional>
#include <memory>
#include <stop_token>
#include <vector>

class QLabel;

namespace slabcast {

class ClipBoxDock;
class HierarchyLoader;
class LevelDock;
class StatsDock;
class TransferFunctionDock;
class Viewport;

/// The workbench window: the viewport in the centre, the level, transfer-function, clip-box and stats
/// docks around it. Composition only: it wires the docks to the viewport and loads data.
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    /// Loads a data file in the background: a `.slabh` hierarchy level by level, any other file with
    /// readVolume() and then its hierarchy built in the background (level 0 is shown meanwhile). Errors are
    /// shown in a message box naming the file; the previous data stays.
    void openFile(const QString& path);
    /// Generates a built-in demo scene in the background.
    void openDemo(const QString& scene, qulonglong points);
    /// Without interaction (scripted screenshots) errors go to the signal only, not to a message box.
    void setInteractive(bool interactive) { m_interactive = interactive; }
    /// Restores the window geometry and dock layout saved when the window last closed (QSettings).
    void restoreLayout();

    /// The data set shown (its finest level), null before the first load.
    std::shared_ptr<const Volume> currentVolume() const { return m_levels.empty() ? nullptr : m_levels.front(); }
    /// The levels shown, finest first.
    const std::vector<std::shared_ptr<const Volume>>& levels() const { return m_levels; }
    Viewport* viewport() const { return m_viewport; }

Q_SIGNALS:
    /// A load started by openFile() or openDemo() ended; `error` is empty on success. For a plain file
    /// this is when level 0 is shown (the hierarchy may still be building).
    void loadFinished(bool ok, const QString& error);
    /// The background hierarchy build of the current data ended (`levels` levels; 0 when it failed).
    void hierarchyReady(int levels);

protected:
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;
    void closeEvent(QCloseEvent* event) override;

private:
    void createActions();
    void createViewport();
    void createDocks();
    void createStatusBar();
    void startLoading(const QString& title, std::function<Volume()> load);
    void loadingFinished();
    void loadFailed(const QString& error);
    void showData(std::vector<std::shared_ptr<const Volume>> levels, bool newData);
    void buildHierarchyInBackground();
    void hierarchyBuilt();
    void cancelHierarchy();

    /// What a background load gives back: a volume, or the error that stopped it.
    struct LoadResult {
        std::shared_ptr<Volume> volume;
        QString error;
    };
    struct HierarchyResult {
        std::shared_ptr<Hierarchy> hierarchy;
        QString error;
        quint64 generation = 0;
    };

    Viewport* m_viewport = nullptr;
    LevelDock* m_levelDock = nullptr;
    TransferFunctionDock* m_tfDock = nullptr;
    ClipBoxDock* m_clipDock = nullptr;
    StatsDock* m_statsDock = nullptr;
    QLabel* m_frameLabel = nullptr;
    QMenu* m_viewMenu = nullptr;
    QFutureWatcher<LoadResult>* m_loader;
    QFutureWatcher<HierarchyResult>* m_builder;
    HierarchyLoader* m_slabhLoader;
    std::stop_source m_buildStop;
    quint64 m_generation = 0; ///< the data set's; a hierarchy built for an older one is dropped
    QString m_loadingTitle;
    bool m_interactive = true;
    std::vector<std::shared_ptr<const Volume>> m_levels; ///< finest first
    std::vector<std::shared_ptr<const Volume>> m_incoming; ///< a .slabh load's levels so far, coarsest first
    int m_incomingTotal = 0;
};

} // namespace slabcast
