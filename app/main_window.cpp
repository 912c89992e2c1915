// SPDX-License-Identifier: BSD-3-Clause
#include "main_window.h"

#include "clip_box_dock.h"
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "level_dock.h"
#include "net/hierarchy_loader.h"
#include "stats_dock.h"
#include "transfer_function_dock.h"
#include "viewport.h"

#include <QApplication>
#include <QCloseEvent>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QLocale>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QSettings>
#include <QStatusBar>
#include <QTimer>
#include <QtConcurrent/QtConcurrentRun>

#include <cmath>

namespace slabcast {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), m_loader(new QFutureWatcher<LoadResult>(this)),
      m_builder(new QFutureWatcher<HierarchyResult>(this)), m_slabhLoader(new HierarchyLoader(this)) {
    setWindowTitle(tr("Slabcast"));
    setAcceptDrops(true);
    createViewport();
    createDocks();
    createActions();
    createStatusBar();
    connect(m_loader, &QFutureWatcher<LoadResult>::finished, this, &MainWindow::loadingFinished);
    connect(m_builder, &QFutureWatcher<HierarchyResult>::finished, this, &MainWindow::hierarchyBuilt);
    connect(m_slabhLoader, &HierarchyLoader::headerReady, this, [this](int levels, qint64) { m_incomingTotal = levels; });
    connect(m_slabhLoader, &HierarchyLoader::levelReady, this,
            [this](int, std::shared_ptr<const Volume> level) {
                m_incoming.push_back(std::move(level));
                const bool first = m_incoming.size() == 1;
                if (first) {
                    ++m_generation;
                    cancelHierarchy();
                }
                showData({m_incoming.rbegin(), m_incoming.rend()}, first);
            });
    connect(m_slabhLoader, &HierarchyLoader::finished, this, [this](bool, const QString& message) {
        if (m_incoming.empty()) {
            loadFailed(message);
            return;
        }
        m_levelDock->setLevels([this] {
            std::vector<std::size_t> points;
            for (const auto& l : m_levels) points.push_back(l->pointCount());
            return points;
        }(), 0);
        if (!message.isEmpty()) statusBar()->showMessage(message, 8000);
        m_incoming.clear();
        Q_EMIT loadFinished(true, QString());
    });
    resize(1200, 800);
}

MainWindow::~MainWindow() {
    cancelHierarchy();
    m_loader->waitForFinished();
    m_builder->waitForFinished();
}

void MainWindow::createViewport() {
    m_viewport = new Viewport(this);
    setCentralWidget(m_viewport);
    connect(m_viewport, &Viewport::renderFailed, this,
            [this](const QString& message) { statusBar()->showMessage(tr("Cannot draw: %1").arg(message), 8000); });
}

void MainWindow::createDocks() {
    m_levelDock = new LevelDock(this);
    m_tfDock = new TransferFunctionDock(this);
    m_clipDock = new ClipBoxDock(this);
    m_statsDock = new StatsDock(this);
    addDockWidget(Qt::RightDockWidgetArea, m_tfDock);
    addDockWidget(Qt::RightDockWidgetArea, m_clipDock);
    addDockWidget(Qt::LeftDockWidgetArea, m_levelDock);
    addDockWidget(Qt::LeftDockWidgetArea, m_statsDock);
    tabifyDockWidget(m_tfDock, m_clipDock);
    m_tfDock->raise();
    // Dock sizes take effect only once the window is laid out: give the viewport most of the width then.
    QTimer::singleShot(0, this, [this] { resizeDocks({m_levelDock, m_tfDock}, {250, 330}, Qt::Horizontal); });

    connect(m_tfDock, &TransferFunctionDock::transferFunctionChanged, m_viewport, &Viewport::setTransferFunction);
    connect(m_tfDock, &TransferFunctionDock::fieldChanged, m_viewport, &Viewport::setField);
    connect(m_clipDock, &ClipBoxDock::clipBoxChanged, m_viewport, &Viewport::setClipBox);
    connect(m_levelDock, &LevelDock::levelChoiceChanged, this, [this] {
        m_viewport->setLevelChoice(m_levelDock->autoLevel(), m_levelDock->fixedLevel(), m_levelDock->budgetSeconds());
    });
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
}

void MainWindow::createActions() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&Open..."), QKeySequence::Open, this, [this] {
        const QString path = QFileDialog::getOpenFileName(
            this, tr("Open data"), QString(),
            tr("Volume data (*.slabh *.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy);;"
               "All files (*)"));
        if (!path.isEmpty()) openFile(path);
    });
    QMenu* demo = file->addMenu(tr("Open &Demo Scene"));
    demo->addAction(tr("Halos (cosmology, 200K points)"), this, [this] { openDemo("halos", 200000); });
    demo->addAction(tr("Marschner-Lobb (200K points)"), this, [this] { openDemo("marschner-lobb", 200000); });
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, qApp, &QApplication::closeAllWindows);

    // The viewport handles these keys itself when it has the focus; the menu shows them.
    QMenu* camera = menuBar()->addMenu(tr("&Camera"));
    camera->addAction(tr("Reset\tR"), m_viewport, &Viewport::resetCamera);
    camera->addAction(tr("Isometric\tI"), m_viewport, &Viewport::viewIsometric);
    camera->addAction(tr("Orthographic / perspective\tO"), m_viewport, &Viewport::toggleProjection);
    camera->addSeparator();
    const struct {
        QString text;
        ViewAxis axis;
    } views[] = {{tr("Look along +X\tX"), ViewAxis::PlusX},       {tr("Look along -X\tShift+X"), ViewAxis::MinusX},
                 {tr("Look along +Y\tY"), ViewAxis::PlusY},       {tr("Look along -Y\tShift+Y"), ViewAxis::MinusY},
                 {tr("Look along +Z\tZ"), ViewAxis::PlusZ},       {tr("Look along -Z\tShift+Z"), ViewAxis::MinusZ}};
    for (const auto& v : views) {
        const ViewAxis axis = v.axis;
        camera->addAction(v.text, m_viewport, [this, axis] { m_viewport->viewAlong(axis); });
    }

    m_viewMenu = menuBar()->addMenu(tr("&View"));
    for (QDockWidget* dock : std::initializer_list<QDockWidget*>{m_levelDock, m_tfDock, m_clipDock, m_statsDock})
        m_viewMenu->addAction(dock->toggleViewAction());
}

void MainWindow::restoreLayout() {
    QSettings settings;
    restoreGeometry(settings.value("mainWindow/geometry").toByteArray());
    restoreState(settings.value("mainWindow/state").toByteArray());
}

void MainWindow::closeEvent(QCloseEvent* event) {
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
    openFile(urls.first().toLocalFile());
}

void MainWindow::openFile(const QString& path) {
    m_loadingTitle = QFileInfo(path).fileName();
    if (path.endsWith(".slabh", Qt::CaseInsensitive)) {
        if (m_loader->isRunning() || m_slabhLoader->isLoading()) {
            statusBar()->showMessage(tr("Still loading %1").arg(m_loadingTitle), 3000);
            return;
        }
        m_incoming.clear();
        m_incomingTotal = 0;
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
    DemoOptions options;
    options.scene = *kind;
    options.points = points;
    startLoading(tr("Demo scene: %1").arg(scene), [options] { return generateDemoScene(options); });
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
            return {std::make_shared<Volume>(load()), {}};
        } catch (const std::exception& e) {
            return {nullptr, QString::fromStdString(e.what())};
        }
    }));
}

void MainWindow::loadFailed(const QString& error) {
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
    showData({std::shared_ptr<const Volume>(std::move(result.volume))}, true);
    statusBar()->showMessage(tr("%1: %2 points").arg(m_loadingTitle).arg(m_levels.front()->pointCount()), 5000);
    Q_EMIT loadFinished(true, QString());
    buildHierarchyInBackground();
}

void MainWindow::showData(std::vector<std::shared_ptr<const Volume>> levels, bool newData) {
    m_levels = std::move(levels);
    m_viewport->setLevels(m_levels, newData);
    std::vector<std::size_t> points;
    for (const auto& l : m_levels) points.push_back(l->pointCount());
    const int pending = m_slabhLoader->isLoading() ? std::max(0, m_incomingTotal - int(m_levels.size()))
                        : m_builder->isRunning()   ? 1
                                                   : 0;
    m_levelDock->setLevels(points, pending);
    if (newData) {
        setWindowTitle(tr("%1 - Slabcast").arg(m_loadingTitle));
        m_tfDock->setVolume(m_levels.front());
        m_clipDock->setDataBounds(m_levels.front()->bounds());
    }
}

void MainWindow::cancelHierarchy() {
    m_buildStop.request_stop();
    m_buildStop = std::stop_source();
}

void MainWindow::buildHierarchyInBackground() {
    if (m_builder->isRunning()) m_builder->waitForFinished(); // cancelled above: ends between levels
    const std::shared_ptr<const Volume> volume = m_levels.front();
    const std::stop_token stop = m_buildStop.get_token();
    const quint64 generation = m_generation;
    m_builder->setFuture(QtConcurrent::run([volume, stop, generation]() -> HierarchyResult {
        try {
            HierarchyOptions options;
            options.stop = stop;
            return {std::make_shared<Hierarchy>(buildHierarchy(*volume, options)), {}, generation};
        } catch (const std::exception& e) {
            return {nullptr, QString::fromStdString(e.what()), generation};
        }
    }));
    // Show that more levels are coming.
    std::vector<std::size_t> points{volume->pointCount()};
    m_levelDock->setLevels(points, 1);
}

void MainWindow::hierarchyBuilt() {
    const HierarchyResult result = m_builder->result();
    if (result.generation != m_generation) return; // built for data no longer shown
    if (!result.hierarchy || result.hierarchy->levels.empty()) {
        statusBar()->showMessage(tr("No hierarchy for %1: %2").arg(m_loadingTitle, result.error), 8000);
        std::vector<std::size_t> points;
        for (const auto& l : m_levels) points.push_back(l->pointCount());
        m_levelDock->setLevels(points, 0);
        Q_EMIT hierarchyReady(0);
        return;
    }
    showData(result.hierarchy->levels, false);
    statusBar()->showMessage(tr("%1: %2 levels").arg(m_loadingTitle).arg(m_levels.size()), 5000);
    Q_EMIT hierarchyReady(int(m_levels.size()));
}

} // namespace slabcast
