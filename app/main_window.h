// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/boundary_surface.h"
#include "data/volume.h"
#include "hierarchy/hierarchy.h"
#include "model/camera.h"
#include "model/probe.h"
#include "model/session.h"
#include "model/transfer_function.h"

#include <QFutureWatcher>
#include <QMainWindow>

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <vector>

class QAction;
class QDockWidget;
class QToolBar;
class QActionGroup;
class QLabel;
class QProgressBar;
class QPushButton;
class QMenu;
class QTimer;
class QUndoStack;

namespace slabcast {

class FrameExportJob;
struct DemoOptions;

class ClipBoxDock;
class HierarchyLoader;
class LevelDock;
class StatsDock;
class TransferFunctionDock;
class Viewport;
class VolumeInfoWidget;

/// The workbench window: the viewport in the centre, the level, transfer-function, clip-box and stats
/// docks around it. Composition only: it wires the docks to the viewport and loads data.
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    /// Loads a data file in the background: a `.slabh` hierarchy level by level, any other file with
    /// readVolume() and then its hierarchy built in the background (level 0 is shown meanwhile). Errors are
    /// shown in a message box naming the file; the previous data stays. A `.slabcast` session is opened with
    /// openSession().
    void openFile(const QString& path);
    /// Generates a built-in demo scene in the background.
    void openDemo(const QString& scene, qulonglong points);
    void openDemo(const DemoOptions& options);
    /// Without interaction (scripted screenshots) errors go to the signal only, not to a message box.
    void setInteractive(bool interactive) { m_interactive = interactive; }
    /// Restores the window geometry and dock layout saved when the window last closed (QSettings).
    void restoreLayout();

    /// The data set shown (its finest level), null before the first load.
    std::shared_ptr<const Volume> currentVolume() const { return m_levels.empty() ? nullptr : m_levels.front(); }
    /// The levels shown, finest first.
    const std::vector<std::shared_ptr<const Volume>>& levels() const { return m_levels; }
    Viewport* viewport() const { return m_viewport; }
    TransferFunctionDock* transferFunctionDock() const { return m_tfDock; }
    ClipBoxDock* clipBoxDock() const { return m_clipDock; }
    LevelDock* levelDock() const { return m_levelDock; }
    QUndoStack* undoStack() const { return m_undo; }
    /// View > Bounding box (checkable, on by default): the data's bounding box drawn as a wireframe.
    QAction* boundingBoxAction() const { return m_boundingBoxAction; }
    QAction* colorLegendAction() const { return m_colorLegendAction; }
    /// Writes the viewport's picture as shown (the colour legend included) to `path` (PNG, JPEG, as its
    /// suffix says); returns the error, empty on success.
    QString saveImage(const QString& path);
    /// The status bar's line for a click's probe (Viewport::probed), in the locale's digits.
    QString probeText(bool found, const ProbeResult& result) const;
    /// Help > Mouse and Keyboard: the viewport's controls (rich text).
    static QString controlsText();
    /// The Data dock's summary of the data shown (what slabcast-cli info prints).
    VolumeInfoWidget* dataInfo() const { return m_dataInfo; }
    /// View > Render settings: background, slab boundary, classification, slab count (actions named
    /// "background:dark", "boundary:nearest", "classification:fragment", "slabs:25" and so on).
    QMenu* renderMenu() const { return m_renderMenu; }
    void setBackground(const glm::dvec3& rgb);
    void setTargetSlabCount(int count);
    /// Open, Save Image, Reset, the isometric and axis views, the projection.
    QToolBar* toolBar() const { return m_toolBar; }
    /// View > Data shape (occupancy): checked, each slab counts only its depth inside the data's boundary.
    QAction* occupancyAction() const { return m_occupancyAction; }
    /// The boundary surface the viewport draws with (null before any data, or while a hierarchy file's is
    /// unknown): the one surfaceChoice() gives once it is computed, the data's own (auto) until then.
    const std::shared_ptr<const BoundarySurface>& boundary() const { return m_boundary; }
    /// View > Data shape surface: the checkable, exclusive action of each choice (triggering one chooses it).
    QAction* surfaceAction(SurfaceChoice::Kind kind) const { return m_surfaceActions[std::size_t(kind)]; }
    /// The boundary surface chosen (View > Data shape surface, or the session's render.surface).
    const SurfaceChoice& surfaceChoice() const { return m_settings.surface; }
    /// Chooses the occupancy's boundary surface: auto (the cells' boundary, else the convex hull; a .slabh's
    /// stored surface) at once, convex or concave computed from the finest level on a worker (a .slabh's once
    /// all its levels are there), shown when it is done (boundaryChanged) unless another choice or other data
    /// came meanwhile. Saved in sessions; a change marks the session unsaved. Throws RangeError for an
    /// invalid choice (SurfaceChoice::validate).
    void setSurfaceChoice(const SurfaceChoice& choice);

    /// Where the hierarchy built for the plain data file shown is offered to be saved: beside the data,
    /// NAME.slabh (NAME: the file name without its last suffix); empty for a demo scene or a `.slabh`.
    QString hierarchySavePath() const;
    /// True when a built hierarchy of the data shown can be saved (it was built from a plain data file).
    bool canSaveHierarchy() const;
    /// Writes the built hierarchy to `path` (atomically, writeHierarchy, with the data file's name, size
    /// and CRC-32) on a worker thread; hierarchySaved follows. Returns false (and does nothing) when there is
    /// no built hierarchy or a save is already running. Errors go to a message box when interactive.
    bool saveHierarchy(const QString& path);

    /// The session of what is shown now: data file (absolute; empty for a demo scene), field, level
    /// choice, camera, transfer function, clip box, the render settings of the last session opened (or the
    /// defaults), size = the viewport's.
    Session currentSession() const;
    /// Reads a ParaView camera (.pvcc) into the viewport; returns the error ("" on success), shown in a
    /// message box when interactive.
    QString importParaViewCamera(const QString& path);
    /// Reads `path` (loadSession) and only then replaces the state: the same data file is re-used,
    /// another is opened in the background and the session applied once it shows (loadFinished follows).
    /// A missing data file asks where it went (interactive only). Returns the error (naming the file),
    /// empty on success; errors and warnings go to a message box when interactive.
    QString openSession(const QString& path);
    /// Writes the current session to `path` atomically; returns the error (naming the file), empty on success.
    QString saveSessionAs(const QString& path);
    /// Applies another session's camera and transfer function to the data shown (undoable). Returns the
    /// error, empty on success.
    QString applySessionView(const QString& path);
    /// The session file saved or opened last, empty when none.
    QString sessionPath() const { return m_sessionPath; }
    /// True when something changed since the session was opened or saved (the title's `*`).
    bool hasUnsavedChanges() const;
    /// Data and session files opened recently, newest first (QSettings "recentFiles", at most 8).
    static QStringList recentFiles();
    static constexpr int kMaxRecentFiles = 8;

Q_SIGNALS:
    /// A load started by openFile() or openDemo() ended; `error` is empty on success. For a plain file
    /// this is when level 0 is shown (the hierarchy may still be building).
    void loadFinished(bool ok, const QString& error);
    /// The background hierarchy build of the current data ended (`levels` levels; 0 when it failed).
    void hierarchyReady(int levels);
    /// A saveHierarchy() ended: `error` is empty on success, else it names the file and the problem.
    void hierarchySaved(const QString& path, const QString& error);
    /// A session was applied to the data shown (after openSession(), once its data is shown).
    void sessionApplied(const QString& path);
    /// boundary() changed: new data's surface, or the one a surface choice gives, now drawn.
    void boundaryChanged();

protected:
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;
    void closeEvent(QCloseEvent* event) override;
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    void createActions();
    void createViewport();
    void createDocks();
    void createStatusBar();
    void startLoading(const QString& title, std::function<Volume()> load);
    void loadingFinished();
    /// The data's own (auto) surface; drawn unless the surface of another choice is drawn already.
    void setBoundary(std::shared_ptr<const BoundarySurface> boundary);
    /// Draws `boundary`, the surface of `choice`.
    void showBoundary(std::shared_ptr<const BoundarySurface> boundary, const SurfaceChoice& choice);
    /// New data: its own surface is drawn until the chosen one is computed; surfaces in flight are dropped.
    void forgetChosenSurface();
    /// Draws the surface m_settings.surface gives the data shown, computing it on a worker when needed.
    void updateSurface();
    /// The convex hull of `level`'s points, computed on a worker and made the boundary when it is done.
    void hullInBackground(std::shared_ptr<const Volume> level);
    void loadFailed(const QString& error);
    void showData(std::vector<std::shared_ptr<const Volume>> levels, bool newData);
    void buildHierarchyInBackground();
    void hierarchyBuilt();
    void cancelHierarchy();
  public:
    /// A background hierarchy build is running (the status bar shows it, with Cancel).
    bool buildingHierarchy() const;
    QPushButton* buildCancelButton() const { return m_buildCancel; }
    /// For tests: called on the build thread after each level of the background hierarchy builds started
    /// from now on, before the build looks at Cancel again (HierarchyOptions::progress). A test blocks in
    /// it to hold the build at a level, so that its Cancel lands mid-build however fast the machine is.
    /// The window's destructor waits for the build: the hook must return. Empty by default.
    void setHierarchyLevelHookForTesting(std::function<void(std::size_t level)> hook) { m_levelHook = std::move(hook); }
  private:
    void offerHierarchySave();
    void saveHierarchyInteractive();
    void hierarchySaveFinished();
    /// The level dock's rows (points, memory; `pendingLevels` still loading) and the stats dock's memory.
    void updateLevelFigures(int pendingLevels);
    void createEditMenu();
    void createHelpMenu();
    void createRenderMenu();
    /// Applies m_settings' background, slicing, boundary mode and classification to the viewport, checks
    /// them in View > Render settings, and marks the session changed.
    void applyRenderSettings();
    void syncRenderMenu();
    void createSessionActions(QMenu* file);
    void applySession(const Session& session, const QString& path);
    bool saveSessionInteractive(bool askPath);
    bool maybeSave();
    void markModified();
    void markClean();
    void updateTitle();
    void addRecentFile(const QString& path);
    void fillRecentMenu();
    void exportPresetsInteractive();
    void exportFrameInteractive();
    void cameraAction(const std::function<void()>& action);
    void commitCamera(const Camera& before);
    bool busy() const;

    /// What a background load gives back: a volume, or the error that stopped it.
    struct LoadResult {
        std::shared_ptr<Volume> volume;
        std::shared_ptr<const BoundarySurface> boundary;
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
    QProgressBar* m_buildProgress = nullptr;
    QPushButton* m_buildCancel = nullptr;
    QMenu* m_viewMenu = nullptr;
    QAction* m_boundingBoxAction = nullptr;
    QAction* m_colorLegendAction = nullptr;
    QDockWidget* m_dataDock = nullptr;
    QToolBar* m_toolBar = nullptr;
    QMenu* m_renderMenu = nullptr;
    QActionGroup* m_backgroundGroup = nullptr;
    QActionGroup* m_boundaryGroup = nullptr;
    QActionGroup* m_classificationGroup = nullptr;
    QActionGroup* m_slabGroup = nullptr;
    VolumeInfoWidget* m_dataInfo = nullptr;
    QAction* m_occupancyAction = nullptr;
    QActionGroup* m_surfaceGroup = nullptr;
    std::array<QAction*, 3> m_surfaceActions{}; ///< by SurfaceChoice::Kind
    QPushButton* m_saveHierarchyButton = nullptr; ///< in the status bar, shown when a built hierarchy can be saved
    std::shared_ptr<const Hierarchy> m_builtHierarchy; ///< of the plain data file shown, null when none
    QString m_builtHierarchySource; ///< the data file it was built from (absolute)
    QFutureWatcher<QString>* m_hierarchySaver = nullptr; ///< the save in flight; its result is the error, empty on success
    QString m_hierarchySavingTo;
    QFutureWatcher<LoadResult>* m_loader;
    QFutureWatcher<HierarchyResult>* m_builder;
    HierarchyLoader* m_slabhLoader;
    std::stop_source m_buildStop;
    std::function<void(std::size_t level)> m_levelHook; ///< setHierarchyLevelHookForTesting
    quint64 m_generation = 0; ///< the data set's; a hierarchy built for an older one is dropped
    QString m_loadingTitle;
    bool m_interactive = true;
    std::vector<std::shared_ptr<const Volume>> m_levels; ///< finest first
    std::shared_ptr<const BoundarySurface> m_boundary;   ///< drawn, for every level
    std::shared_ptr<const BoundarySurface> m_autoBoundary; ///< the data's own: its cells', its hull, a .slabh's
    SurfaceChoice m_boundaryChoice;  ///< the choice m_boundary is the surface of
    std::size_t m_boundaryPoints = 0; ///< the points of the level it was computed from (not auto)
    quint64 m_surfaceGeneration = 0; ///< of the latest surface asked for; a surface computed for another is dropped
    std::optional<std::pair<SurfaceChoice, std::size_t>> m_surfacePending; ///< in flight: choice, level points
    std::shared_ptr<const BoundarySurface> m_incomingBoundary; ///< a hierarchy file's, while it loads
    std::size_t m_hullPoints = 0; ///< points of the level whose hull m_boundary is (0: not a hull of a level)
    FrameExportJob* m_exportJob = nullptr;
    std::vector<std::shared_ptr<const Volume>> m_incoming; ///< a .slabh load's levels so far, coarsest first
    int m_incomingTotal = 0;

    QUndoStack* m_undo = nullptr;
    QMenu* m_recentMenu = nullptr;
    QString m_dataPath;        ///< absolute path of the data shown, empty for a demo scene
    QString m_pendingDataPath; ///< of the load in flight
    QString m_dataTitle;       ///< the data shown, for the title
    QString m_sessionPath;
    Session m_settings;        ///< render settings (slicing, boundary, ...) of the last session, or defaults
    std::optional<Session> m_pendingSession; ///< applied once its data shows
    QString m_pendingSessionPath;
    bool m_modified = false;   ///< changes that are not on the undo stack (level choice, field)
    bool m_applying = false;   ///< state set by undo/redo or a session: no new undo commands
    TransferFunction m_lastTf;
    std::optional<Bounds> m_lastClip;
    Camera m_cameraAtPress;
    bool m_cameraPressed = false;
    std::optional<Camera> m_cameraBeforeWheel;
    QTimer* m_wheelCommit = nullptr;
};

} // namespace slabcast
