// SPDX-License-Identifier: BSD-3-Clause
#include "main_window.h"

#include "export_frame_dialog.h"
#include "frame_export_job.h"

#include <QProgressBar>
#include <QProgressDialog>

#include "clip_box_dock.h"
#include "data/error.h"
#include "data/volume_summary.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy_file.h"
#include "io/file_buffer.h"
#include "io/volume_reader.h"
#include "level_dock.h"
#include "model/preset_export.h"
#include "net/hierarchy_loader.h"
#include "stats_dock.h"
#include "transfer_function_dock.h"
#include "undo_commands.h"
#include "viewport.h"
#include "volume_info_widget.h"

#include <QActionGroup>
#include <QApplication>
#include <QClipboard>
#include <QColorDialog>
#include <QCloseEvent>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QKeyEvent>
#include <QLabel>
#include <QLocale>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPushButton>
#include <QSettings>
#include <QStatusBar>
#include <QToolBar>
#include <QTimer>
#include <QUndoStack>
#include <QtConcurrent/QtConcurrentRun>
#include <QFuture>

#include <cmath>
#include <filesystem>

namespace slabcast {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), m_loader(new QFutureWatcher<LoadResult>(this)),
      m_builder(new QFutureWatcher<HierarchyResult>(this)), m_slabhLoader(new HierarchyLoader(this)),
      m_undo(new QUndoStack(this)), m_wheelCommit(new QTimer(this)) {
    m_hierarchySaver = new QFutureWatcher<QString>(this);
    setWindowTitle(tr("Slabcast"));
    setAcceptDrops(true);
    m_settings.background = {0.1, 0.1, 0.12}; // the viewport's default
    // A burst of wheel steps is one camera move: committed once the wheel rests.
    m_wheelCommit->setSingleShot(true);
    m_wheelCommit->setInterval(400);
    connect(m_wheelCommit, &QTimer::timeout, this, [this] {
        if (!m_cameraBeforeWheel) return;
        const Camera before = *m_cameraBeforeWheel;
        m_cameraBeforeWheel.reset();
        commitCamera(before);
    });
    connect(m_undo, &QUndoStack::cleanChanged, this, &MainWindow::updateTitle);
    createViewport();
    // The picture on screen is the one a session of these settings exports.
    m_viewport->setPictureSettings(m_settings.slicing, m_settings.boundary, m_settings.classification);
    m_viewport->setOccupancy(m_settings.occupancy);
    createDocks();
    createActions();
    createStatusBar();
    connect(m_loader, &QFutureWatcher<LoadResult>::finished, this, &MainWindow::loadingFinished);
    connect(m_builder, &QFutureWatcher<HierarchyResult>::finished, this, &MainWindow::hierarchyBuilt);
    connect(m_hierarchySaver, &QFutureWatcher<QString>::finished, this, &MainWindow::hierarchySaveFinished);
    connect(m_slabhLoader, &HierarchyLoader::headerReady, this, [this](int levels, qint64) { m_incomingTotal = levels; });
    connect(m_slabhLoader, &HierarchyLoader::boundaryReady, this, [this](std::shared_ptr<const BoundarySurface> surface) {
        // Before the first level: the coarsest level is drawn with the data's shape the moment it arrives.
        m_incomingBoundary = surface && surface->usable() ? std::move(surface) : nullptr;
        if (!m_incoming.empty()) setBoundary(m_incomingBoundary);
    });
    connect(m_slabhLoader, &HierarchyLoader::levelReady, this,
            [this](int, std::shared_ptr<const Volume> level) {
                m_incoming.push_back(level);
                const bool first = m_incoming.size() == 1;
                if (first) {
                    ++m_generation;
                    cancelHierarchy();
                    forgetChosenSurface();
                    setBoundary(m_incomingBoundary);
                }
                // A version-1 file holds no surface: the hull of the finest level that has arrived.
                if (!m_incomingBoundary) hullInBackground(level);
                showData({m_incoming.rbegin(), m_incoming.rend()}, first);
            });
    connect(m_slabhLoader, &HierarchyLoader::finished, this, [this](bool, const QString& message) {
        if (m_incoming.empty()) {
            m_pendingSession.reset();
            loadFailed(message);
            return;
        }
        updateLevelFigures(0);
        if (!message.isEmpty()) statusBar()->showMessage(message, 8000);
        m_incoming.clear();
        updateSurface(); // a convex or concave hull of the finest level, now that it is there
        Q_EMIT loadFinished(true, QString());
    });
    resize(1200, 800);
}

MainWindow::~MainWindow() {
    cancelHierarchy();
    m_loader->waitForFinished();
    m_builder->waitForFinished();
    m_hierarchySaver->waitForFinished(); // a half-written temp file is not left behind
    // The undo stack, a child, is destroyed after this destructor and emits cleanChanged on its way: that
    // must not reach updateTitle() of a MainWindow that is gone (UBSan found the call).
    disconnect(m_undo, nullptr, this, nullptr);
}

void MainWindow::createViewport() {
    m_viewport = new Viewport(this);
    setCentralWidget(m_viewport);
    m_viewport->installEventFilter(this); // camera snapshots for undo: a drag, a key, a wheel burst
    connect(m_viewport, &Viewport::renderFailed, this,
            [this](const QString& message) { statusBar()->showMessage(tr("Cannot draw: %1").arg(message), 8000); });
    connect(m_viewport, &Viewport::probed, this, [this](bool found, const ProbeResult& r) {
        statusBar()->showMessage(probeText(found, r), 15000);
    });
}

void MainWindow::createDocks() {
    m_levelDock = new LevelDock(this);
    m_tfDock = new TransferFunctionDock(this);
    m_clipDock = new ClipBoxDock(this);
    m_statsDock = new StatsDock(this);
    // What the data holds, as slabcast-cli info prints it: format, points, cells by type, fields with their
    // ranges, bounds, spacing, memory.
    m_dataDock = new QDockWidget(tr("Data"), this);
    m_dataDock->setObjectName("dataDock"); // for saveState
    m_dataInfo = new VolumeInfoWidget(m_dataDock);
    m_dataInfo->setMessage(tr("No data"));
    m_dataDock->setWidget(m_dataInfo);
    addDockWidget(Qt::RightDockWidgetArea, m_tfDock);
    addDockWidget(Qt::RightDockWidgetArea, m_clipDock);
    addDockWidget(Qt::RightDockWidgetArea, m_dataDock);
    addDockWidget(Qt::LeftDockWidgetArea, m_levelDock);
    addDockWidget(Qt::LeftDockWidgetArea, m_statsDock);
    tabifyDockWidget(m_tfDock, m_clipDock);
    tabifyDockWidget(m_clipDock, m_dataDock);
    m_tfDock->raise();
    // Dock sizes take effect only once the window is laid out: give the viewport most of the width then.
    QTimer::singleShot(0, this, [this] { resizeDocks({m_levelDock, m_tfDock}, {250, 330}, Qt::Horizontal); });

    connect(m_tfDock, &TransferFunctionDock::transferFunctionChanged, m_viewport, &Viewport::setTransferFunction);
    connect(m_tfDock, &TransferFunctionDock::fieldChanged, m_viewport, &Viewport::setField);
    connect(m_clipDock, &ClipBoxDock::clipBoxChanged, m_viewport, &Viewport::setClipBox);
    // Undo: each edit becomes a command holding the state before and after it.
    connect(m_tfDock, &TransferFunctionDock::transferFunctionChanged, this, [this](const TransferFunction& tf) {
        if (!m_applying && !sameTransferFunction(m_lastTf, tf)) {
            m_undo->push(new TransferFunctionCommand(m_lastTf, tf, m_tfDock->lastEditKey(), [this](const TransferFunction& t) {
                m_applying = true;
                m_tfDock->applyTransferFunction(t);
                m_applying = false;
            }));
        }
        m_lastTf = tf;
    });
    connect(m_tfDock, &TransferFunctionDock::fieldChanged, this, [this] {
        if (!m_applying) markModified();
        if (!m_applying && m_tfDock->currentFieldIsConstant()) statusBar()->showMessage(m_tfDock->fieldNote(), 10000);
    });
    connect(m_clipDock, &ClipBoxDock::clipBoxChanged, this, [this](const std::optional<Bounds>& box) {
        if (!m_applying && !sameClipBox(m_lastClip, box)) {
            m_undo->push(new ClipBoxCommand(m_lastClip, box, m_clipDock->lastEditKey(), [this](const std::optional<Bounds>& b) {
                m_applying = true;
                m_clipDock->setClipBox(b);
                m_applying = false;
            }));
        }
        m_lastClip = box;
    });
    connect(m_levelDock, &LevelDock::levelChoiceChanged, this, [this] {
        m_viewport->setLevelChoice(m_levelDock->autoLevel(), m_levelDock->fixedLevel(), m_levelDock->budgetSeconds(),
                                   m_levelDock->refineCap());
        if (!m_applying) markModified();
    });
    connect(m_levelDock, &LevelDock::reducedResolutionChanged, m_viewport, &Viewport::setReducedResolutionWhileNavigating);
    connect(m_viewport, &Viewport::frameRendered, this, [this](int level, const FrameStats& stats, double seconds) {
        const std::vector<double> times = m_viewport->levelTimes();
        if (std::size_t(level) < times.size() && std::isfinite(times[std::size_t(level)]))
            m_levelDock->setFrameTime(level, times[std::size_t(level)]);
        m_statsDock->addFrame(level, stats, seconds);
        m_frameLabel->setText(tr("Level %1 | %2 points | %3 ms")
                                  .arg(level)
                                  .arg(QLocale().toString(qulonglong(stats.points)))
                                  .arg(seconds * 1000.0, 0, 'f', 1));
    });
}

void MainWindow::createStatusBar() {
    m_frameLabel = new QLabel(this);
    m_frameLabel->setMinimumWidth(300);
    statusBar()->addPermanentWidget(m_frameLabel);
    // The background hierarchy build: a busy bar naming the level being built, and Cancel.
    m_buildProgress = new QProgressBar(this);
    m_buildProgress->setRange(0, 0);
    m_buildProgress->setMaximumWidth(220);
    m_buildProgress->setTextVisible(true);
    m_buildProgress->hide();
    statusBar()->addPermanentWidget(m_buildProgress);
    m_buildCancel = new QPushButton(tr("Cancel"), this);
    m_buildCancel->setToolTip(tr("Stop building the hierarchy (the finest level stays shown)"));
    m_buildCancel->hide();
    statusBar()->addPermanentWidget(m_buildCancel);
    connect(m_buildCancel, &QPushButton::clicked, this, &MainWindow::cancelHierarchy);
    m_saveHierarchyButton = new QPushButton(tr("Save hierarchy..."), this);
    m_saveHierarchyButton->setToolTip(tr("Save the levels built for this file beside it (.slabh): "
                                         "it then opens without building them again."));
    m_saveHierarchyButton->hide();
    statusBar()->addPermanentWidget(m_saveHierarchyButton);
    connect(m_saveHierarchyButton, &QPushButton::clicked, this, &MainWindow::saveHierarchyInteractive);
}

void MainWindow::createActions() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* openAction = file->addAction(tr("&Open..."), QKeySequence::Open, this, [this] {
        if (!maybeSave()) return;
        const QString path = QFileDialog::getOpenFileName(
            this, tr("Open data or a session"), QString(),
            tr("Volume data and sessions (*.slabh *.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh "
               "*.hierarchy *.slabcast);;Slabcast sessions (*.slabcast);;All files (*)"));
        if (!path.isEmpty()) openFile(path);
    });
    QMenu* demo = file->addMenu(tr("Open &Demo Scene"));
    demo->addAction(tr("Halos (cosmology, 200K points)"), this, [this] {
        if (maybeSave()) openDemo("halos", 200000);
    });
    demo->addAction(tr("Marschner-Lobb (200K points)"), this, [this] {
        if (maybeSave()) openDemo("marschner-lobb", 200000);
    });
    demo->addAction(tr("Boundary layer (flow past a post, 200K points, hexahedra)"), this, [this] {
        if (maybeSave()) openDemo("boundary-layer", 200000);
    });
    m_recentMenu = file->addMenu(tr("Open &Recent"));
    connect(m_recentMenu, &QMenu::aboutToShow, this, &MainWindow::fillRecentMenu);
    file->addSeparator();
    createSessionActions(file);
    file->addSeparator();
    // The viewport's picture as shown, the colour legend included (Export Frame makes larger ones).
    QAction* saveImageAction = file->addAction(tr("Save &Image..."), this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, tr("Save Image"), QString(),
                                                          tr("PNG images (*.png);;JPEG images (*.jpg)"));
        if (path.isEmpty()) return;
        const QString error = saveImage(path);
        if (!error.isEmpty()) QMessageBox::warning(this, tr("Save Image"), error);
        else statusBar()->showMessage(tr("Saved %1").arg(path), 5000);
    });
    file->addAction(tr("&Copy Image"), QKeySequence::Copy, this, [this] {
        if (!currentVolume()) return;
        QGuiApplication::clipboard()->setImage(m_viewport->grabFramebuffer());
        statusBar()->showMessage(tr("The picture is on the clipboard"), 3000);
    });
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, qApp, &QApplication::closeAllWindows);

    createEditMenu();
    // The viewport handles these keys itself when it has the focus; the menu shows them.
    QMenu* camera = menuBar()->addMenu(tr("&Camera"));
    QAction* reset =
        camera->addAction(tr("Reset\tR"), this, [this] { cameraAction([this] { m_viewport->resetCamera(); }); });
    QAction* isometric =
        camera->addAction(tr("Isometric\tI"), this, [this] { cameraAction([this] { m_viewport->viewIsometric(); }); });
    QAction* projection = camera->addAction(tr("Orthographic / perspective\tO"), this,
                                            [this] { cameraAction([this] { m_viewport->toggleProjection(); }); });
    camera->addSeparator();
    std::vector<QAction*> axisViews;
    const struct {
        QString text;
        ViewAxis axis;
    } views[] = {{tr("Look along +X\tX"), ViewAxis::PlusX},       {tr("Look along -X\tShift+X"), ViewAxis::MinusX},
                 {tr("Look along +Y\tY"), ViewAxis::PlusY},       {tr("Look along -Y\tShift+Y"), ViewAxis::MinusY},
                 {tr("Look along +Z\tZ"), ViewAxis::PlusZ},       {tr("Look along -Z\tShift+Z"), ViewAxis::MinusZ}};
    for (const auto& v : views) {
        const ViewAxis axis = v.axis;
        axisViews.push_back(camera->addAction(
            v.text, this, [this, axis] { cameraAction([this, axis] { m_viewport->viewAlong(axis); }); }));
    }

    // The toolbar: what a user reaches for most, in the menus too.
    m_toolBar = addToolBar(tr("Main"));
    m_toolBar->setObjectName("mainToolBar"); // for saveState
    m_toolBar->setToolButtonStyle(Qt::ToolButtonTextOnly);
    m_toolBar->addAction(openAction);
    m_toolBar->addAction(saveImageAction);
    m_toolBar->addSeparator();
    const auto button = [this](QAction* action, const QString& text, const QString& tip) {
        QAction* a = m_toolBar->addAction(text, action, &QAction::trigger);
        a->setToolTip(tip);
    };
    button(reset, tr("Reset"), tr("Reset the view (R)"));
    button(isometric, tr("Iso"), tr("Isometric view (I)"));
    button(axisViews[0], tr("+X"), tr("Look along +X (X)"));
    button(axisViews[2], tr("+Y"), tr("Look along +Y (Y)"));
    button(axisViews[4], tr("+Z"), tr("Look along +Z (Z)"));
    button(projection, tr("Ortho/Persp"), tr("Orthographic or perspective projection (O)"));

    // File, Edit, Session, Camera, View.
    QMenu* session = new QMenu(tr("&Session"), this);
    session->addAction(tr("&Apply to current data..."), this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Apply session"), QString(),
                                                          tr("Slabcast sessions (*.slabcast);;All files (*)"));
        if (!path.isEmpty()) applySessionView(path);
    });
    session->addAction(tr("Import ParaView &camera (.pvcc)..."), this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Import ParaView camera"), QString(),
                                                          tr("ParaView cameras (*.pvcc);;All files (*)"));
        if (!path.isEmpty()) importParaViewCamera(path);
    });
    menuBar()->insertMenu(camera->menuAction(), session);

    m_viewMenu = menuBar()->addMenu(tr("&View"));
    for (QDockWidget* dock : std::initializer_list<QDockWidget*>{m_levelDock, m_tfDock, m_clipDock, m_dataDock, m_statsDock})
        m_viewMenu->addAction(dock->toggleViewAction());
    m_viewMenu->addAction(m_toolBar->toggleViewAction());
    m_viewMenu->addSeparator();
    m_boundingBoxAction = m_viewMenu->addAction(tr("&Bounding box"));
    m_boundingBoxAction->setCheckable(true);
    m_boundingBoxAction->setChecked(m_viewport->showBoundingBox());
    m_boundingBoxAction->setToolTip(tr("Draw the data's bounding box as a wireframe"));
    connect(m_boundingBoxAction, &QAction::toggled, m_viewport, &Viewport::setShowBoundingBox);
    m_colorLegendAction = m_viewMenu->addAction(tr("Colour &legend"));
    m_colorLegendAction->setCheckable(true);
    m_colorLegendAction->setChecked(m_viewport->showColorLegend());
    m_colorLegendAction->setToolTip(tr("The field's name, the colours of the transfer function and their values, at "
                                       "the edge where it hides the least of the data"));
    connect(m_colorLegendAction, &QAction::toggled, m_viewport, &Viewport::setShowColorLegend);
    m_occupancyAction = m_viewMenu->addAction(tr("Data &shape (occupancy)"));
    m_occupancyAction->setCheckable(true);
    m_occupancyAction->setChecked(m_viewport->occupancy());
    m_occupancyAction->setToolTip(tr("Each slab counts only the part of its depth inside the data's boundary, so that "
                                     "silhouettes, holes and separate parts keep their shape; off is the paper's "
                                     "method"));
    connect(m_occupancyAction, &QAction::toggled, this, [this](bool on) {
        m_viewport->setOccupancy(on);
        m_settings.occupancy = on;
        if (!m_applying) markModified(); // not an undo step, but the session has changed
    });
    createRenderMenu();
    QMenu* surface = m_viewMenu->addMenu(tr("Data shape s&urface"));
    surface->setToolTipsVisible(true);
    m_surfaceGroup = new QActionGroup(this);
    m_surfaceGroup->setExclusive(true);
    const std::array<std::pair<QString, QString>, 3> entries{{
        {tr("&Cells' boundary, else convex hull (auto)"),
         tr("The boundary of the data's cells; for a point cloud, the convex hull of its points; for a .slabh "
            "hierarchy, the surface it stores")},
        {tr("Con&vex hull"), tr("The convex hull of the points, even for data with cells")},
        {tr("Con&cave hull"), tr("The concave hull of the points (an alpha shape, alpha from their spacing): a "
                                 "point cloud's voids and notches stay empty. Computed in the background")},
    }};
    for (std::size_t kind = 0; kind < entries.size(); ++kind) {
        QAction* action = surface->addAction(entries[kind].first);
        action->setToolTip(entries[kind].second);
        action->setCheckable(true);
        action->setData(int(kind));
        m_surfaceGroup->addAction(action);
        m_surfaceActions[kind] = action;
    }
    m_surfaceActions[std::size_t(m_settings.surface.kind)]->setChecked(true);
    connect(m_surfaceGroup, &QActionGroup::triggered, this, [this](QAction* action) {
        const auto kind = SurfaceChoice::Kind(action->data().toInt());
        if (kind == m_settings.surface.kind) return; // the same kind keeps a session's alpha
        setSurfaceChoice({kind, std::nullopt});
    });
    createHelpMenu();
}

void MainWindow::createRenderMenu() {
    // What makes the picture besides the data and the transfer function, as sessions and the CLI have it. The
    // picture on screen is the one a session of these settings exports.
    m_renderMenu = m_viewMenu->addMenu(tr("&Render settings"));
    m_renderMenu->setToolTipsVisible(true);
    const auto group = [this](QMenu* menu) {
        auto* g = new QActionGroup(menu);
        g->setExclusive(true);
        return g;
    };
    const auto choice = [](QMenu* menu, QActionGroup* g, const QString& text, const QString& name,
                           const QString& tip = {}) {
        QAction* a = menu->addAction(text);
        a->setCheckable(true);
        a->setObjectName(name);
        a->setToolTip(tip);
        g->addAction(a);
        return a;
    };

    QMenu* background = m_renderMenu->addMenu(tr("&Background"));
    m_backgroundGroup = group(background);
    const struct {
        QString text, name;
        glm::dvec3 rgb;
    } backgrounds[] = {{tr("&Dark (as ParaView)"), "background:dark", {0.1, 0.1, 0.12}},
                       {tr("&Black"), "background:black", {0.0, 0.0, 0.0}},
                       {tr("&Grey"), "background:grey", {0.32, 0.34, 0.43}},
                       {tr("&White"), "background:white", {1.0, 1.0, 1.0}}};
    for (const auto& b : backgrounds) {
        QAction* a = choice(background, m_backgroundGroup, b.text, b.name);
        const glm::dvec3 rgb = b.rgb;
        a->setData(QColor::fromRgbF(float(rgb.x), float(rgb.y), float(rgb.z)));
        connect(a, &QAction::triggered, this, [this, rgb] { setBackground(rgb); });
    }
    background->addSeparator();
    background->addAction(tr("&Other colour..."), this, [this] {
        const glm::dvec3 now = m_settings.background;
        const QColor picked = QColorDialog::getColor(QColor::fromRgbF(float(now.x), float(now.y), float(now.z)), this,
                                                     tr("Background"));
        if (picked.isValid()) setBackground({picked.redF(), picked.greenF(), picked.blueF()});
    });

    QMenu* boundary = m_renderMenu->addMenu(tr("Slab &boundary"));
    boundary->setToolTipsVisible(true);
    m_boundaryGroup = group(boundary);
    const struct {
        QString text, tip;
        BoundaryMode mode;
    } boundaries[] = {
        {tr("&Nearest (default)"), tr("Each slab covers the box's cut, with the nearest point's value at its corners"),
         BoundaryMode::Nearest},
        {tr("&Hull"), tr("Each slab covers its points' convex hull only (the paper's)"), BoundaryMode::Hull},
        {tr("&Transparent"), tr("Each slab covers the box's cut, transparent at its corners"), BoundaryMode::Transparent},
    };
    for (const auto& b : boundaries) {
        QAction* a = choice(boundary, m_boundaryGroup, b.text,
                            "boundary:" + QString::fromStdString(boundaryModeName(b.mode)), b.tip);
        const BoundaryMode mode = b.mode;
        connect(a, &QAction::triggered, this, [this, mode] {
            m_settings.boundary = mode;
            applyRenderSettings();
        });
    }

    QMenu* classification = m_renderMenu->addMenu(tr("&Classification"));
    m_classificationGroup = group(classification);
    for (const auto& [text, c] : {std::pair{tr("Per &fragment (default)"), Classification::PerFragment},
                                  std::pair{tr("Per &vertex"), Classification::PerVertex}}) {
        QAction* a = choice(classification, m_classificationGroup, text,
                            "classification:" + QString::fromStdString(classificationName(c)));
        const Classification value = c;
        connect(a, &QAction::triggered, this, [this, value] {
            m_settings.classification = value;
            applyRenderSettings();
        });
    }

    QMenu* slabs = m_renderMenu->addMenu(tr("&Slabs"));
    slabs->setToolTipsVisible(true);
    m_slabGroup = group(slabs);
    for (int count : {12, 25, 50, 100, 200}) {
        QAction* a = choice(slabs, m_slabGroup,
                            count == kDefaultTargetSlabCount ? tr("%1 (default)").arg(count) : QString::number(count),
                            QString("slabs:%1").arg(count),
                            tr("Slice into about %1 slabs (more: thinner slabs, fewer points each)").arg(count));
        a->setData(count);
        connect(a, &QAction::triggered, this, [this, count] { setTargetSlabCount(count); });
    }
    slabs->addSeparator();
    slabs->addAction(tr("&Other..."), this, [this] {
        bool ok = false;
        const int count = QInputDialog::getInt(this, tr("Slabs"), tr("Target slab count:"),
                                               m_settings.slicing.targetSlabCount.value_or(kDefaultTargetSlabCount), 1,
                                               10000, 1, &ok);
        if (ok) setTargetSlabCount(count);
    });
    syncRenderMenu();
}

void MainWindow::setBackground(const glm::dvec3& rgb) {
    m_settings.background = rgb;
    applyRenderSettings();
}

void MainWindow::setTargetSlabCount(int count) {
    m_settings.slicing.targetSlabCount = count;
    applyRenderSettings();
}

void MainWindow::applyRenderSettings() {
    m_viewport->setBackground(m_settings.background);
    m_viewport->setPictureSettings(m_settings.slicing, m_settings.boundary, m_settings.classification);
    syncRenderMenu();
    if (!m_applying) markModified(); // not an undo step, but the session has changed
}

void MainWindow::syncRenderMenu() {
    if (!m_renderMenu) return;
    const glm::dvec3 bg = m_settings.background;
    const QColor now = QColor::fromRgbF(float(bg.x), float(bg.y), float(bg.z));
    for (QAction* a : m_backgroundGroup->actions()) a->setChecked(a->data().value<QColor>() == now);
    const QString boundary = "boundary:" + QString::fromStdString(boundaryModeName(m_settings.boundary));
    for (QAction* a : m_boundaryGroup->actions()) a->setChecked(a->objectName() == boundary);
    const QString classification = "classification:" + QString::fromStdString(classificationName(m_settings.classification));
    for (QAction* a : m_classificationGroup->actions()) a->setChecked(a->objectName() == classification);
    const int target = m_settings.slicing.targetSlabCount.value_or(-1);
    for (QAction* a : m_slabGroup->actions()) a->setChecked(a->data().toInt() == target);
}

QString MainWindow::probeText(bool found, const ProbeResult& r) const {
    if (!found) return tr("No data point under the cursor");
    const auto volume = currentVolume();
    const int field = m_tfDock->currentField();
    const QString name = volume && field >= 0 && std::size_t(field) < volume->fields.size()
                             ? QString::fromStdString(volume->fields[std::size_t(field)].name)
                             : tr("value");
    const QLocale l = locale();
    const QString text = tr("%1 = %2 at (%3, %4, %5), point %6")
                             .arg(name, l.toString(r.value, 'g', 6), l.toString(r.position.x, 'g', 6),
                                  l.toString(r.position.y, 'g', 6), l.toString(r.position.z, 'g', 6))
                             .arg(l.toString(qulonglong(r.point)));
    return r.visible ? text : tr("%1 (transparent: nothing visible under the cursor)").arg(text);
}

QString MainWindow::controlsText() {
    return tr("<table cellspacing=4>"
              "<tr><td><b>Left click</b></td><td>read the value under the cursor (status bar)</td></tr>"
              "<tr><td><b>Left drag</b></td><td>rotate (trackball)</td></tr>"
              "<tr><td><b>Middle drag</b>, <b>Shift+left drag</b></td><td>pan</td></tr>"
              "<tr><td><b>Right drag</b>, <b>wheel</b>, <b>pinch</b></td><td>zoom (right drag up: closer)</td></tr>"
              "<tr><td><b>R</b></td><td>reset the view</td></tr>"
              "<tr><td><b>X</b>, <b>Y</b>, <b>Z</b></td><td>look along an axis (with Shift: from the other side)</td></tr>"
              "<tr><td><b>I</b></td><td>isometric view</td></tr>"
              "<tr><td><b>O</b></td><td>perspective or orthographic</td></tr>"
              "<tr><td><b>Ctrl+Z</b>, <b>Ctrl+Shift+Z</b></td><td>undo, redo (camera moves and edits)</td></tr>"
              "<tr><td><b>Ctrl+O</b>, <b>Ctrl+S</b></td><td>open data or a session, save the session</td></tr>"
              "</table>"
              "<p>Transfer function: double click adds a point (on the colour bar: a colour point), drag moves it, "
              "a right click or Delete removes it.</p>");
}

void MainWindow::createHelpMenu() {
    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&Mouse and Keyboard"), QKeySequence::HelpContents, this, [this] {
        QMessageBox box(QMessageBox::NoIcon, tr("Mouse and Keyboard"), controlsText(), QMessageBox::Close, this);
        box.setTextFormat(Qt::RichText);
        box.exec();
    });
    help->addAction(tr("&About Slabcast"), this, [this] {
        QMessageBox::about(
            this, tr("About Slabcast"),
            tr("<p><b>Slabcast %1</b></p>"
               "<p>An interactive previewer for volume data on arbitrary meshes: the mesh's points are sliced into "
               "view-aligned slabs, each triangulated and composited, with a hierarchy of levels for navigation "
               "(after Kreylos et al., <i>A Multi-Resolution Interactive Previewer for Volumetric Data on "
               "Arbitrary Meshes</i>).</p>"
               "<p>Qt %2, OpenGL renderer: %3</p>")
                .arg(QApplication::applicationVersion(), QString::fromUtf8(qVersion()),
                     m_viewport->renderer().isEmpty() ? tr("not started") : m_viewport->renderer().toHtmlEscaped()));
    });
}

QString MainWindow::saveImage(const QString& path) {
    if (!currentVolume()) return tr("Cannot save %1: no data is shown").arg(path);
    const QImage image = m_viewport->grabFramebuffer();
    if (image.isNull() || !image.save(path)) return tr("Cannot write %1").arg(path);
    return {};
}

void MainWindow::restoreLayout() {
    QSettings settings;
    restoreGeometry(settings.value("mainWindow/geometry").toByteArray());
    restoreState(settings.value("mainWindow/state").toByteArray());
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (!maybeSave()) {
        event->ignore();
        return;
    }
    if (m_interactive) {
        QSettings settings;
        settings.setValue("mainWindow/geometry", saveGeometry());
        settings.setValue("mainWindow/state", saveState());
    }
    QMainWindow::closeEvent(event);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
    if (event->mimeData()->hasUrls() && event->mimeData()->urls().first().isLocalFile()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
    const QList<QUrl> urls = event->mimeData()->urls();
    if (urls.isEmpty() || !urls.first().isLocalFile()) return;
    event->acceptProposedAction();
    if (!maybeSave()) return;
    const QString path = urls.first().toLocalFile();
    if (path.endsWith(".slabcast", Qt::CaseInsensitive)) openSession(path);
    else openFile(path);
}

bool MainWindow::busy() const { return m_loader->isRunning() || m_slabhLoader->isLoading(); }

void MainWindow::openFile(const QString& path) {
    // File > Open, Open Recent, drag and drop and the command line all take sessions as well.
    if (path.endsWith(".slabcast", Qt::CaseInsensitive)) {
        openSession(path);
        return;
    }
    if (busy()) {
        statusBar()->showMessage(tr("Still loading %1").arg(m_loadingTitle), 3000);
        return;
    }
    m_loadingTitle = QFileInfo(path).fileName();
    m_pendingDataPath = QFileInfo(path).absoluteFilePath();
    if (path.endsWith(".slabh", Qt::CaseInsensitive)) {
        m_incoming.clear();
        m_incomingTotal = 0;
        m_incomingBoundary.reset();
        statusBar()->showMessage(tr("Loading %1 ...").arg(m_loadingTitle));
        m_slabhLoader->load(path);
        return;
    }
    const std::string file = path.toStdString();
    startLoading(m_loadingTitle, [file] { return readVolume(file); });
}

void MainWindow::openDemo(const QString& scene, qulonglong points) {
    const auto kind = demoSceneFromName(scene.toStdString());
    if (!kind) {
        const QString error = tr("Unknown demo scene %1").arg(scene);
        if (m_interactive) QMessageBox::warning(this, tr("Slabcast"), error);
        Q_EMIT loadFinished(false, error);
        return;
    }
    if (busy()) {
        statusBar()->showMessage(tr("Still loading %1").arg(m_loadingTitle), 3000);
        return;
    }
    DemoOptions options;
    options.scene = *kind;
    options.points = points;
    openDemo(options);
}

void MainWindow::openDemo(const DemoOptions& options) {
    if (busy()) {
        statusBar()->showMessage(tr("Still loading %1").arg(m_loadingTitle), 3000);
        return;
    }
    m_pendingDataPath.clear();
    const auto name = demoSceneName(options.scene);
    startLoading(tr("Demo scene: %1").arg(QString::fromUtf8(name.data(), qsizetype(name.size()))),
                 [options] { return generateDemoScene(options); });
}

void MainWindow::startLoading(const QString& title, std::function<Volume()> load) {
    if (m_loader->isRunning() || m_slabhLoader->isLoading()) {
        statusBar()->showMessage(tr("Still loading %1").arg(m_loadingTitle), 3000);
        return;
    }
    m_loadingTitle = title;
    statusBar()->showMessage(tr("Loading %1 ...").arg(title));
    // Errors are caught on the worker and reported on the GUI thread: nothing is half-loaded.
    m_loader->setFuture(QtConcurrent::run([load = std::move(load)]() -> LoadResult {
        try {
            auto volume = std::make_shared<Volume>(load());
            // Once per data set, for every level: the first picture already has the data's shape.
            auto boundary = std::make_shared<const BoundarySurface>(boundaryOf(*volume));
            return {std::move(volume), std::move(boundary), {}};
        } catch (const std::exception& e) {
            return {nullptr, nullptr, QString::fromStdString(e.what())};
        }
    }));
}

void MainWindow::hullInBackground(std::shared_ptr<const Volume> level) {
    const quint64 generation = m_generation;
    QtConcurrent::run([level] { return std::make_shared<const BoundarySurface>(convexHullOfPoints(*level)); })
        .then(this, [this, generation, points = level->pointCount()](std::shared_ptr<const BoundarySurface> hull) {
            // Only for the data still shown, and never a coarser level's hull over a finer one's.
            if (generation != m_generation || m_incomingBoundary || points < m_hullPoints) return;
            setBoundary(std::move(hull));
            m_hullPoints = points;
        });
}

void MainWindow::setBoundary(std::shared_ptr<const BoundarySurface> boundary) {
    m_hullPoints = 0;
    m_autoBoundary = std::move(boundary);
    // Until the chosen surface is computed the data's own stands in, so that the picture has a shape at once.
    if (m_boundaryChoice.kind == SurfaceChoice::Kind::Auto) showBoundary(m_autoBoundary, SurfaceChoice{});
}

void MainWindow::showBoundary(std::shared_ptr<const BoundarySurface> boundary, const SurfaceChoice& choice) {
    m_boundary = std::move(boundary);
    m_boundaryChoice = choice;
    m_viewport->setBoundary(m_boundary);
    Q_EMIT boundaryChanged();
}

void MainWindow::forgetChosenSurface() {
    m_boundaryChoice = {};
    m_boundaryPoints = 0;
    m_surfacePending.reset();
    ++m_surfaceGeneration;
}

void MainWindow::setSurfaceChoice(const SurfaceChoice& choice) {
    choice.validate();
    const bool changed = choice != m_settings.surface;
    m_settings.surface = choice;
    m_surfaceActions[std::size_t(choice.kind)]->setChecked(true);
    // Not an undo step, as the occupancy is not one; but the session has changed.
    if (changed && !m_applying) markModified();
    updateSurface();
}

void MainWindow::updateSurface() {
    if (m_levels.empty() || m_slabhLoader->isLoading()) return; // a .slabh's levels: once they are all there
    const SurfaceChoice choice = m_settings.surface;
    if (choice.kind == SurfaceChoice::Kind::Auto) {
        m_surfacePending.reset();
        ++m_surfaceGeneration; // a hull in flight is not wanted any more
        if (m_boundaryChoice != choice || m_boundary != m_autoBoundary) showBoundary(m_autoBoundary, choice);
        return;
    }
    // The finest level holds all the data's points: its hull is the data's (every level shares it).
    const std::shared_ptr<const Volume> level = m_levels.front();
    const std::pair<SurfaceChoice, std::size_t> wanted{choice, level->pointCount()};
    if ((m_boundaryChoice == choice && m_boundaryPoints == wanted.second) || m_surfacePending == wanted) return;
    m_surfacePending = wanted;
    const quint64 generation = ++m_surfaceGeneration, data = m_generation;
    statusBar()->showMessage(choice.kind == SurfaceChoice::Kind::Concave ? tr("Computing the concave hull ...")
                                                                         : tr("Computing the convex hull ..."));
    struct Computed {
        std::shared_ptr<const BoundarySurface> surface;
        QString error;
    };
    // An alpha shape of 300,000 points takes seconds: never on the GUI thread.
    QtConcurrent::run([level, choice]() -> Computed {
        try {
            return {std::make_shared<const BoundarySurface>(boundaryFor(*level, choice)), {}};
        } catch (const std::exception& e) {
            return {nullptr, QString::fromStdString(e.what())};
        }
    }).then(this, [this, generation, data, choice, points = wanted.second](Computed computed) {
        // Only the latest choice for the data still shown.
        if (generation != m_surfaceGeneration || data != m_generation) return;
        m_surfacePending.reset();
        if (!computed.surface) {
            statusBar()->showMessage(tr("Cannot compute the data's surface: %1").arg(computed.error), 8000);
            return;
        }
        showBoundary(std::move(computed.surface), choice);
        m_boundaryPoints = points;
        statusBar()->showMessage(
            m_boundary->usable()
                ? tr("Data shape: %1").arg(QString::fromStdString(occupancyDescription(m_boundary.get())))
                : tr("The concave hull has no tetrahedron inside (alpha below the points' spacing): the data "
                     "shape is off"),
            8000);
    });
}

void MainWindow::loadFailed(const QString& error) {
    m_pendingSession.reset(); // a session whose data cannot be read changes nothing
    statusBar()->showMessage(tr("Loading failed"), 5000);
    if (m_interactive)
        QMessageBox::warning(this, tr("Slabcast"), tr("Cannot open %1:\n%2").arg(m_loadingTitle, error));
    Q_EMIT loadFinished(false, error);
}

void MainWindow::loadingFinished() {
    LoadResult result = m_loader->result();
    if (!result.volume) {
        loadFailed(result.error);
        return;
    }
    if (result.volume->pointCount() == 0 || result.volume->fields.empty()) {
        loadFailed(tr("%1 has no points with a field to draw").arg(m_loadingTitle));
        return;
    }
    ++m_generation;
    cancelHierarchy();
    forgetChosenSurface();
    setBoundary(std::move(result.boundary));
    showData({std::shared_ptr<const Volume>(std::move(result.volume))}, true);
    updateSurface(); // the choice of the session applied, or the one made before
    const QString loaded = tr("%1: %2 points").arg(m_loadingTitle).arg(m_levels.front()->pointCount());
    if (m_tfDock->currentFieldIsConstant()) // no field varies: the picture is empty, say why (issue 20)
        statusBar()->showMessage(loaded + " - " + m_tfDock->fieldNote(), 15000);
    else
        statusBar()->showMessage(loaded, 5000);
    Q_EMIT loadFinished(true, QString());
    buildHierarchyInBackground();
}

void MainWindow::showData(std::vector<std::shared_ptr<const Volume>> levels, bool newData) {
    m_levels = std::move(levels);
    m_viewport->setLevels(m_levels, newData);
    const int pending = m_slabhLoader->isLoading() ? std::max(0, m_incomingTotal - int(m_levels.size()))
                        : m_builder->isRunning()   ? 1
                                                   : 0;
    updateLevelFigures(pending);
    if (newData) {
        m_builtHierarchy.reset(); // of the data shown before
        m_builtHierarchySource.clear();
        if (m_saveHierarchyButton) m_saveHierarchyButton->hide();
        m_dataPath = m_pendingDataPath;
        m_dataTitle = m_loadingTitle;
        m_dataInfo->setVolume(m_loadingTitle, *m_levels.front()); // a file's volume still has its cells here
        m_applying = true;
        m_tfDock->setVolume(m_levels.front());
        m_clipDock->setDataBounds(m_levels.front()->bounds());
        m_applying = false;
        m_lastTf = m_tfDock->transferFunction();
        m_lastClip = m_clipDock->clipBox();
        m_undo->clear(); // edits of other data do not apply to this one
        if (!m_dataPath.isEmpty()) addRecentFile(m_dataPath);
        if (m_pendingSession) {
            const Session session = *m_pendingSession;
            m_pendingSession.reset();
            applySession(session, m_pendingSessionPath);
        } else {
            m_sessionPath.clear();
            markClean();
        }
    }
}

void MainWindow::cancelHierarchy() {
    m_buildStop.request_stop();
    m_buildStop = std::stop_source();
    if (m_buildProgress) m_buildProgress->setFormat(tr("Cancelling..."));
}

bool MainWindow::buildingHierarchy() const {
    return m_builder->isRunning();
}

void MainWindow::buildHierarchyInBackground() {
    if (m_builder->isRunning()) m_builder->waitForFinished(); // cancelled above: ends between levels
    const std::shared_ptr<const Volume> volume = m_levels.front();
    const std::stop_token stop = m_buildStop.get_token();
    const quint64 generation = m_generation;
    m_buildProgress->setFormat(tr("Building levels..."));
    m_buildProgress->show();
    m_buildCancel->show();
    m_builder->setFuture(QtConcurrent::run([this, volume, stop, generation, hook = m_levelHook,
                                            boundary = m_boundary]() -> HierarchyResult {
        try {
            HierarchyOptions options;
            options.stop = stop;
            options.boundary = boundary;
            // Called on the worker after each level; the window outlives the build (its destructor waits).
            options.progress = [this, &hook](std::size_t level, const LevelReport& report) {
                const QString text = tr("Level %1 built: %2 points").arg(level).arg(report.points);
                QMetaObject::invokeMethod(this, [this, text] { m_buildProgress->setFormat(text); },
                                          Qt::QueuedConnection);
                if (hook) hook(level);
            };
            return {std::make_shared<Hierarchy>(buildHierarchy(*volume, options)), {}, generation};
        } catch (const std::exception& e) {
            return {nullptr, QString::fromStdString(e.what()), generation};
        }
    }));
    updateLevelFigures(1); // more levels are coming
}

void MainWindow::hierarchyBuilt() {
    m_buildProgress->hide();
    m_buildCancel->hide();
    const HierarchyResult result = m_builder->result();
    if (result.generation != m_generation) return; // built for data no longer shown
    if (!result.hierarchy || result.hierarchy->levels.empty()) {
        statusBar()->showMessage(tr("No hierarchy for %1: %2").arg(m_loadingTitle, result.error), 8000);
        updateLevelFigures(0);
        Q_EMIT hierarchyReady(0);
        return;
    }
    showData(result.hierarchy->levels, false);
    statusBar()->showMessage(tr("%1: %2 levels").arg(m_loadingTitle).arg(m_levels.size()), 5000);
    if (!m_dataPath.isEmpty()) {
        m_builtHierarchy = result.hierarchy;
        m_builtHierarchySource = m_dataPath;
        offerHierarchySave();
    }
    Q_EMIT hierarchyReady(int(m_levels.size()));
}

// ---- Undo / redo --------------------------------------------------------------------------------------

void MainWindow::updateLevelFigures(int pendingLevels) {
    std::vector<std::size_t> points, memory;
    std::uint64_t total = 0;
    for (const auto& l : m_levels) {
        points.push_back(l->pointCount());
        memory.push_back(l->memoryBytes());
        total += l->memoryBytes();
    }
    m_levelDock->setLevels(points, memory, pendingLevels);
    m_statsDock->setMemoryBytes(total);
}

QString MainWindow::hierarchySavePath() const {
    if (m_builtHierarchySource.isEmpty()) return {};
    const QFileInfo data(m_builtHierarchySource);
    return data.dir().filePath(data.completeBaseName() + QStringLiteral(".slabh"));
}

bool MainWindow::canSaveHierarchy() const { return m_builtHierarchy && !m_builtHierarchySource.isEmpty(); }

void MainWindow::offerHierarchySave() {
    if (!m_interactive || !canSaveHierarchy()) return;
    m_saveHierarchyButton->setText(tr("Save hierarchy as %1").arg(QFileInfo(hierarchySavePath()).fileName()));
    m_saveHierarchyButton->show();
}

void MainWindow::saveHierarchyInteractive() {
    const QString path = hierarchySavePath();
    if (path.isEmpty()) return;
    if (QFileInfo::exists(path) &&
        QMessageBox::question(this, tr("Save hierarchy"), tr("%1 exists. Replace it?").arg(path),
                              QMessageBox::Yes | QMessageBox::No, QMessageBox::No) != QMessageBox::Yes)
        return;
    if (saveHierarchy(path)) m_saveHierarchyButton->hide();
}

bool MainWindow::saveHierarchy(const QString& path) {
    if (!canSaveHierarchy() || m_hierarchySaver->isRunning()) return false;
    std::shared_ptr<const Hierarchy> hierarchy = m_builtHierarchy;
    if (m_boundary && m_boundary->usable() && hierarchy->boundary != m_boundary) {
        // The file stores the surface drawn (as build --surface does): the build began with the data's own.
        auto withSurface = std::make_shared<Hierarchy>(*hierarchy);
        withSurface->boundary = m_boundary;
        hierarchy = std::move(withSurface);
    }
    const std::filesystem::path source = m_builtHierarchySource.toStdString();
    const std::filesystem::path target = path.toStdString();
    m_hierarchySavingTo = path;
    statusBar()->showMessage(tr("Saving %1 ...").arg(QFileInfo(path).fileName()));
    m_hierarchySaver->setFuture(QtConcurrent::run([hierarchy, source, target]() -> QString {
        try {
            HierarchySource info;
            info.name = source.filename().string();
            info.bytes = std::filesystem::file_size(source);
            info.crc32 = fileCrc32(source);
            writeHierarchy(target, *hierarchy, info);
            return {};
        } catch (const std::exception& e) {
            return QString::fromStdString(e.what());
        }
    }));
    return true;
}

void MainWindow::hierarchySaveFinished() {
    const QString error = m_hierarchySaver->result();
    const QString path = m_hierarchySavingTo;
    if (error.isEmpty()) {
        statusBar()->showMessage(tr("Saved %1").arg(QFileInfo(path).fileName()), 5000);
    } else {
        statusBar()->showMessage(tr("Hierarchy not saved"), 5000);
        if (m_interactive)
            QMessageBox::warning(this, tr("Save hierarchy"), tr("Cannot save %1:\n%2").arg(path, error));
        if (canSaveHierarchy() && m_interactive) offerHierarchySave(); // try again
    }
    Q_EMIT hierarchySaved(path, error.isEmpty() ? QString() : tr("Cannot save %1: %2").arg(path, error));
}

void MainWindow::createEditMenu() {
    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    QAction* undo = m_undo->createUndoAction(this, tr("&Undo"));
    undo->setShortcut(QKeySequence::Undo);
    QAction* redo = m_undo->createRedoAction(this, tr("&Redo"));
    redo->setShortcut(QKeySequence::Redo);
    edit->addAction(undo);
    edit->addAction(redo);
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
    if (watched == m_viewport) {
        switch (event->type()) {
        case QEvent::MouseButtonPress:
            if (!m_cameraPressed) {
                m_cameraPressed = true;
                m_cameraAtPress = m_viewport->camera();
            }
            break;
        case QEvent::MouseButtonRelease:
            if (m_cameraPressed && static_cast<QMouseEvent*>(event)->buttons() == Qt::NoButton) {
                m_cameraPressed = false;
                const Camera before = m_cameraAtPress;
                // After the viewport has handled the release.
                QTimer::singleShot(0, this, [this, before] { commitCamera(before); });
            }
            break;
        case QEvent::Wheel:
        case QEvent::NativeGesture: // a pinch: one camera move, like a wheel burst
            if (!m_cameraBeforeWheel) m_cameraBeforeWheel = m_viewport->camera();
            m_wheelCommit->start();
            break;
        case QEvent::KeyPress: {
            // Only the view keys move the camera: a bare Ctrl, or Ctrl+Z on its way to Undo, is no camera step.
            if (!Viewport::isViewKey(*static_cast<QKeyEvent*>(event))) break;
            const Camera before = m_viewport->camera();
            QTimer::singleShot(0, this, [this, before] { commitCamera(before); });
            break;
        }
        default: break;
        }
    }
    return QMainWindow::eventFilter(watched, event);
}

void MainWindow::cameraAction(const std::function<void()>& action) {
    const Camera before = m_viewport->camera();
    action();
    commitCamera(before);
}

void MainWindow::commitCamera(const Camera& before) {
    const Camera after = m_viewport->camera();
    if (m_applying || sameCamera(before, after)) return;
    m_undo->push(new CameraCommand(before, after, [this](const Camera& c) { m_viewport->setCamera(c); }));
}

// ---- Title and unsaved changes -------------------------------------------------------------------------

bool MainWindow::hasUnsavedChanges() const { return m_modified || !m_undo->isClean(); }

void MainWindow::markModified() {
    m_modified = true;
    updateTitle();
}

void MainWindow::markClean() {
    m_modified = false;
    m_undo->setClean();
    updateTitle();
}

void MainWindow::updateTitle() {
    const QString name = !m_sessionPath.isEmpty() ? QFileInfo(m_sessionPath).fileName() : m_dataTitle;
    // "[*]" is where Qt shows the '*' of windowModified.
    setWindowTitle(name.isEmpty() ? tr("Slabcast") : tr("%1[*] - Slabcast").arg(name));
    // A demo scene has no data file, so its session cannot be saved: nothing to mark as unsaved.
    setWindowModified(!name.isEmpty() && !m_dataPath.isEmpty() && hasUnsavedChanges());
}

bool MainWindow::maybeSave() {
    // A demo scene has no data file, so its session cannot be saved: nothing to ask.
    if (!m_interactive || !hasUnsavedChanges() || m_dataPath.isEmpty()) return true;
    const QString name = !m_sessionPath.isEmpty() ? QFileInfo(m_sessionPath).fileName() : m_dataTitle;
    const auto answer = QMessageBox::warning(this, tr("Slabcast"),
                                             tr("The session of %1 has unsaved changes.\nSave them?").arg(name),
                                             QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel,
                                             QMessageBox::Save);
    if (answer == QMessageBox::Save) return saveSessionInteractive(false);
    return answer == QMessageBox::Discard;
}

// ---- Sessions -----------------------------------------------------------------------------------------

void MainWindow::createSessionActions(QMenu* file) {
    file->addAction(tr("Open &Session..."), this, [this] {
        if (!maybeSave()) return;
        const QString path = QFileDialog::getOpenFileName(this, tr("Open session"), QString(),
                                                          tr("Slabcast sessions (*.slabcast);;All files (*)"));
        if (!path.isEmpty()) openSession(path);
    });
    file->addAction(tr("&Save Session"), QKeySequence::Save, this, [this] { saveSessionInteractive(false); });
    file->addAction(tr("Save Session &As..."), QKeySequence::SaveAs, this, [this] { saveSessionInteractive(true); });
    file->addSeparator();
    file->addAction(tr("Export &Presets..."), this, &MainWindow::exportPresetsInteractive);
    file->addAction(tr("Export &Frame..."), this, &MainWindow::exportFrameInteractive);
}

QString MainWindow::importParaViewCamera(const QString& path) {
    try {
        const FileBuffer file = FileBuffer::read(path.toStdString());
        const Camera camera = parseParaViewCamera(file.text(), path.toStdString());
        const Camera before = m_viewport->camera();
        m_viewport->setCamera(camera);
        commitCamera(before); // an undo step, as a drag is
        return {};
    } catch (const std::exception& e) {
        const QString message = QString::fromUtf8(e.what());
        if (m_interactive) QMessageBox::warning(this, tr("Import ParaView camera"), message);
        return message;
    }
}

// File > Export Frame: the current view, through the same exportFrameExr() as slabcast-cli render, on the
// export job's own thread; a progress dialog with Cancel follows it.
void MainWindow::exportFrameInteractive() {
    if (m_levels.empty()) return;
    if (!m_exportJob) {
        m_exportJob = new FrameExportJob(this);
        connect(m_exportJob, &FrameExportJob::finished, this, [this](bool ok, const QString& message, double s) {
            if (ok)
                statusBar()->showMessage(tr("%1 in %2 s").arg(message).arg(s, 0, 'f', 1), 10000);
            else if (message != QLatin1String("cancelled") && m_interactive)
                QMessageBox::warning(this, tr("Export Frame"), tr("Cannot export the frame:\n%1").arg(message));
        });
    }
    if (m_exportJob->isRunning()) return;
    const Session session = currentSession();
    ExportFrameDialog dialog(this);
    std::vector<std::size_t> points;
    for (const auto& level : m_levels)
        points.push_back(level->pointCount());
    dialog.setLevels(points, 0);
    ExportRequest initial;
    initial.width = session.width;
    initial.height = session.height;
    dialog.setRequest(initial);
    if (dialog.exec() != QDialog::Accepted) return;
    ExportScene scene;
    scene.levels = m_levels;
    scene.field = std::size_t(std::max(0, m_tfDock->currentField()));
    scene.camera = session.camera;
    scene.transferFunction = session.transferFunction;
    scene.pipeline.slicing = session.slicing;
    scene.pipeline.boundary = session.boundary;
    scene.pipeline.clipBox = session.clipBox;
    scene.pipeline.coverSlabDepth = session.occupancy && m_boundary && m_boundary->usable();
    scene.compositor.classification = session.classification;
    scene.compositor.background = session.background;
    if (session.occupancy) scene.boundary = m_boundary;
    scene.dataName = m_dataPath.toStdString();
    try {
        m_exportJob->start(std::move(scene), dialog.request());
        makeExportProgressDialog(*m_exportJob, this)->show();
    } catch (const std::exception& e) {
        QMessageBox::warning(this, tr("Export Frame"), tr("Cannot export the frame:\n%1").arg(QString::fromUtf8(e.what())));
    }
}

Session MainWindow::currentSession() const {
    Session s = m_settings;
    s.dataFile = m_dataPath.toStdString();
    const auto volume = currentVolume();
    const int field = m_tfDock->currentField();
    s.field = volume && field >= 0 && std::size_t(field) < volume->fields.size() ? volume->fields[std::size_t(field)].name
                                                                                 : std::string();
    s.level.automatic = m_levelDock->autoLevel();
    s.level.fixed = m_levelDock->fixedLevel();
    s.level.budgetMs = m_levelDock->budgetSeconds() * 1000.0;
    s.level.cap = m_levelDock->refineCap();
    s.camera = m_viewport->camera();
    s.transferFunction = m_tfDock->transferFunction();
    s.clipBox = m_clipDock->clipBox();
    s.width = std::max(1, m_viewport->width());
    s.height = std::max(1, m_viewport->height());
    return s;
}

QString MainWindow::saveSessionAs(const QString& path) {
    if (m_dataPath.isEmpty() || !currentVolume())
        return tr("Cannot save %1:\nthe data shown has no file (a demo scene); open a data file first").arg(path);
    try {
        saveSession(path.toStdString(), currentSession());
    } catch (const std::exception& e) {
        return tr("Cannot save %1:\n%2").arg(path, QString::fromStdString(e.what()));
    }
    m_sessionPath = QFileInfo(path).absoluteFilePath();
    markClean();
    addRecentFile(m_sessionPath);
    statusBar()->showMessage(tr("Saved %1").arg(QFileInfo(path).fileName()), 5000);
    return {};
}

bool MainWindow::saveSessionInteractive(bool askPath) {
    QString path = m_sessionPath;
    if (askPath || path.isEmpty()) {
        const QString suggested = !m_sessionPath.isEmpty() ? m_sessionPath
                                  : !m_dataPath.isEmpty()  ? QFileInfo(m_dataPath).absolutePath() + "/" +
                                                                QFileInfo(m_dataPath).completeBaseName() + ".slabcast"
                                                           : QString();
        path = QFileDialog::getSaveFileName(this, tr("Save session"), suggested,
                                            tr("Slabcast sessions (*.slabcast);;All files (*)"));
        if (path.isEmpty()) return false;
        if (QFileInfo(path).suffix().isEmpty()) path += ".slabcast";
    }
    const QString error = saveSessionAs(path);
    if (error.isEmpty()) return true;
    if (m_interactive) QMessageBox::warning(this, tr("Slabcast"), error);
    return false;
}

QString MainWindow::openSession(const QString& path) {
    auto fail = [this](const QString& error) {
        statusBar()->showMessage(tr("Session not opened"), 5000);
        if (m_interactive) QMessageBox::warning(this, tr("Slabcast"), error);
        return error;
    };
    if (busy()) return fail(tr("Cannot open %1 while %2 is still loading").arg(path, m_loadingTitle));
    // Parse first: a bad session leaves everything as it is.
    LoadedSession loaded;
    try {
        loaded = loadSession(path.toStdString());
    } catch (const std::exception& e) {
        return fail(tr("Cannot open session %1:\n%2").arg(path, QString::fromStdString(e.what())));
    }
    if (!loaded.warnings.empty()) {
        QStringList lines;
        for (const std::string& w : loaded.warnings) lines << QString::fromStdString(w);
        statusBar()->showMessage(tr("%1: %2 warnings").arg(QFileInfo(path).fileName()).arg(lines.size()), 8000);
        if (m_interactive)
            QMessageBox::information(this, tr("Slabcast"), tr("Session %1:\n%2").arg(path, lines.join('\n')));
    }
    Session session = loaded.session;
    const std::string data = session.dataFile.generic_string();
    if (data.rfind("demo:", 0) == 0) {
        // A session of a demo scene (slabcast-cli render demo:... --save-session): the scene with its options.
        DemoOptions options;
        try {
            options = demoOptionsFromDescription(std::string_view(data).substr(5));
        } catch (const std::exception& e) {
            return fail(tr("Cannot open session %1:\n%2").arg(path, QString::fromStdString(e.what())));
        }
        m_pendingSession = session;
        m_pendingSessionPath = QFileInfo(path).absoluteFilePath();
        openDemo(options);
        return {};
    }
    std::error_code ec;
    if (!std::filesystem::exists(session.dataFile, ec)) {
        const QString missing = QString::fromStdString(session.dataFile.string());
        if (!m_interactive) return fail(tr("Cannot open session %1:\nits data file %2 does not exist").arg(path, missing));
        QMessageBox::information(this, tr("Slabcast"),
                                 tr("The data file of session %1 is missing:\n%2\nPlease locate it.").arg(path, missing));
        const QString found = QFileDialog::getOpenFileName(
            this, tr("Where is %1?").arg(QFileInfo(missing).fileName()), QFileInfo(path).absolutePath(),
            tr("Volume data (*.slabh *.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy);;"
               "All files (*)"));
        if (found.isEmpty()) return fail(tr("Session %1 not opened: its data file %2 is missing").arg(path, missing));
        session.dataFile = QFileInfo(found).absoluteFilePath().toStdString();
    }
    const QString dataPath = QFileInfo(QString::fromStdString(session.dataFile.string())).absoluteFilePath();
    const QString sessionPath = QFileInfo(path).absoluteFilePath();
    if (currentVolume() && dataPath == m_dataPath) {
        applySession(session, sessionPath);
        return {};
    }
    m_pendingSession = session;
    m_pendingSessionPath = sessionPath;
    openFile(dataPath);
    return {};
}

void MainWindow::applySession(const Session& session, const QString& path) {
    const auto volume = currentVolume();
    if (!volume) return;
    QStringList problems;
    m_applying = true;
    const int fallback = volume->fields.empty() ? 0 : int(defaultFieldIndex(*volume)); // the first that varies
    int field = fallback;
    if (!session.field.empty()) {
        field = -1;
        for (std::size_t i = 0; i < volume->fields.size(); ++i)
            if (volume->fields[i].name == session.field) field = int(i);
        if (field < 0) {
            field = fallback;
            if (!volume->fields.empty())
                problems << tr("the data has no field %1; showing %2")
                                .arg(QString::fromStdString(session.field),
                                     QString::fromStdString(volume->fields[std::size_t(field)].name));
        }
    }
    if (field != m_tfDock->currentField()) m_tfDock->setCurrentField(field);
    try {
        m_tfDock->applyTransferFunction(session.transferFunction);
    } catch (const std::exception& e) {
        problems << QString::fromStdString(e.what());
    }
    m_clipDock->setClipBox(session.clipBox);
    m_levelDock->setBudgetMilliseconds(int(std::lround(session.level.budgetMs)));
    m_levelDock->setRefineCap(session.level.cap);
    m_levelDock->setFixedLevel(session.level.fixed);
    m_levelDock->setAutoLevel(session.level.automatic);
    try {
        m_viewport->setCamera(session.camera);
    } catch (const std::exception& e) {
        problems << QString::fromStdString(e.what());
    }
    m_occupancyAction->setChecked(session.occupancy); // toggled: the viewport and m_settings follow
    m_viewport->setOccupancy(session.occupancy);
    m_settings = session;
    applyRenderSettings(); // background, slicing, boundary, classification; the menu checks them
    setSurfaceChoice(session.surface); // validated by loadSession; computed in the background when needed
    m_applying = false;
    m_lastTf = m_tfDock->transferFunction();
    m_lastClip = m_clipDock->clipBox();
    m_undo->clear();
    m_sessionPath = path;
    markClean();
    if (!path.isEmpty()) addRecentFile(path);
    if (!problems.isEmpty()) {
        statusBar()->showMessage(problems.join("; "), 8000);
        if (m_interactive) QMessageBox::warning(this, tr("Slabcast"), tr("Session %1:\n%2").arg(path, problems.join('\n')));
    }
    Q_EMIT sessionApplied(path);
}

QString MainWindow::applySessionView(const QString& path) {
    if (!currentVolume()) return tr("No data is shown");
    LoadedSession loaded;
    try {
        loaded = loadSession(path.toStdString());
    } catch (const std::exception& e) {
        const QString error = tr("Cannot open session %1:\n%2").arg(path, QString::fromStdString(e.what()));
        if (m_interactive) QMessageBox::warning(this, tr("Slabcast"), error);
        return error;
    }
    m_undo->beginMacro(tr("Apply session %1").arg(QFileInfo(path).fileName()));
    try {
        m_tfDock->applyTransferFunction(loaded.session.transferFunction);
    } catch (const std::exception&) {
        // validated by loadSession
    }
    cameraAction([this, &loaded] { m_viewport->setCamera(loaded.session.camera); });
    m_undo->endMacro();
    statusBar()->showMessage(tr("Applied the camera and transfer function of %1").arg(QFileInfo(path).fileName()), 5000);
    return {};
}

void MainWindow::exportPresetsInteractive() {
    const QString folder = QFileDialog::getExistingDirectory(this, tr("Export presets to"));
    if (folder.isEmpty()) return;
    bool ok = false;
    const QStringList targets = {tr("ParaView"), tr("VisIt"), tr("OSPRay")};
    const QString target = QInputDialog::getItem(this, tr("Export presets"), tr("Renderer:"), targets, 0, false, &ok);
    if (!ok) return;
    const PresetTarget kind = target == targets[1] ? PresetTarget::VisIt
                              : target == targets[2] ? PresetTarget::OSPRay
                                                     : PresetTarget::ParaView;
    const QString base = !m_sessionPath.isEmpty() ? QFileInfo(m_sessionPath).completeBaseName()
                         : !m_dataPath.isEmpty()  ? QFileInfo(m_dataPath).completeBaseName()
                                                  : QStringLiteral("slabcast");
    try {
        const auto files = exportPresets(currentSession(), kind, folder.toStdString(), base.toStdString());
        QStringList names;
        for (const auto& f : files) names << QString::fromStdString(f.string());
        QMessageBox::information(this, tr("Slabcast"), tr("Wrote:\n%1").arg(names.join('\n')));
    } catch (const std::exception& e) {
        QMessageBox::warning(this, tr("Slabcast"), tr("Cannot export presets to %1:\n%2").arg(folder, QString::fromStdString(e.what())));
    }
}

// ---- Recent files -------------------------------------------------------------------------------------

QStringList MainWindow::recentFiles() { return QSettings().value("recentFiles").toStringList(); }

void MainWindow::addRecentFile(const QString& path) {
    QStringList files = recentFiles();
    const QString absolute = QFileInfo(path).absoluteFilePath();
    files.removeAll(absolute);
    files.prepend(absolute);
    while (files.size() > kMaxRecentFiles) files.removeLast();
    QSettings().setValue("recentFiles", files);
}

void MainWindow::fillRecentMenu() {
    m_recentMenu->clear();
    const QStringList files = recentFiles();
    for (int i = 0; i < files.size(); ++i) {
        const QString path = files[i];
        QAction* action = m_recentMenu->addAction(QStringLiteral("&%1 %2").arg(i + 1).arg(QFileInfo(path).fileName()),
                                                  this, [this, path] {
                                                      if (!maybeSave()) return;
                                                      if (path.endsWith(".slabcast", Qt::CaseInsensitive)) openSession(path);
                                                      else openFile(path);
                                                  });
        action->setToolTip(path);
        action->setStatusTip(path);
    }
    if (files.isEmpty()) m_recentMenu->addAction(tr("No recent files"))->setEnabled(false);
    m_recentMenu->addSeparator();
    m_recentMenu->addAction(tr("&Clear list"), this, [] { QSettings().remove("recentFiles"); });
}

} // namespace slabcast
