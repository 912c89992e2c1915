// SPDX-License-Identifier: BSD-3-Clause
#include "main_window.h"

#include "data/error.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "volume_info_widget.h"

#include <QApplication>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>
#include <QtConcurrent/QtConcurrentRun>

namespace slabcast {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), m_info(new VolumeInfoWidget(this)),
      m_loader(new QFutureWatcher<LoadResult>(this)) {
    setWindowTitle(tr("Slabcast"));
    setCentralWidget(m_info);
    createActions();
    connect(m_loader, &QFutureWatcher<LoadResult>::finished, this, &MainWindow::loadingFinished);
    resize(900, 640);
}

MainWindow::~MainWindow() { m_loader->waitForFinished(); }

void MainWindow::createActions() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&Open..."), QKeySequence::Open, this, [this] {
        const QString path = QFileDialog::getOpenFileName(
            this, tr("Open data"), QString(),
            tr("Volume data (*.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy);;"
               "All files (*)"));
        if (!path.isEmpty()) openFile(path);
    });
    QMenu* demo = file->addMenu(tr("Open &Demo Scene"));
    demo->addAction(tr("Halos (cosmology, 200K points)"), this, [this] { openDemo("halos", 200000); });
    demo->addAction(tr("Marschner-Lobb (200K points)"), this, [this] { openDemo("marschner-lobb", 200000); });
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, qApp, &QApplication::closeAllWindows);
}

void MainWindow::openFile(const QString& path) {
    const std::string file = path.toStdString();
    startLoading(QFileInfo(path).fileName(), [file] { return readVolume(file); });
}

void MainWindow::openDemo(const QString& scene, qulonglong points) {
    const auto kind = demoSceneFromName(scene.toStdString());
    if (!kind) {
        QMessageBox::warning(this, tr("Slabcast"), tr("Unknown demo scene %1").arg(scene));
        return;
    }
    DemoOptions options;
    options.scene = *kind;
    options.points = points;
    startLoading(tr("Demo scene: %1").arg(scene), [options] { return generateDemoScene(options); });
}

void MainWindow::startLoading(const QString& title, std::function<Volume()> load) {
    if (m_loader->isRunning()) {
        statusBar()->showMessage(tr("Still loading %1").arg(m_loadingTitle), 3000);
        return;
    }
    m_loadingTitle = title;
    m_info->setMessage(tr("Loading %1 ...").arg(title));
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

void MainWindow::loadingFinished() {
    LoadResult result = m_loader->result();
    if (!result.volume) {
        statusBar()->showMessage(tr("Loading failed"), 5000);
        if (m_volume) m_info->setVolume(windowTitle(), *m_volume);
        else m_info->setMessage(tr("No data loaded."));
        if (m_interactive)
            QMessageBox::warning(this, tr("Slabcast"), tr("Cannot open %1:\n%2").arg(m_loadingTitle, result.error));
        Q_EMIT loadFinished(false, result.error);
        return;
    }
    m_volume = std::move(result.volume);
    setWindowTitle(tr("%1 - Slabcast").arg(m_loadingTitle));
    m_info->setVolume(m_loadingTitle, *m_volume);
    statusBar()->showMessage(tr("%1: %2 points").arg(m_loadingTitle).arg(m_volume->pointCount()), 5000);
    Q_EMIT loadFinished(true, QString());
}

} // namespace slabcast
