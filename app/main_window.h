// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

#include <QFutureWatcher>
#include <QMainWindow>

#include <memory>

namespace slabcast {

class VolumeInfoWidget;

/// The workbench window. For now it shows what the loaded scene holds; composition only.
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    /// Loads a data file in the background; errors are shown in a message box.
    void openFile(const QString& path);
    /// Generates a built-in demo scene in the background.
    void openDemo(const QString& scene, qulonglong points);
    /// Without interaction (scripted screenshots) errors go to the signal only, not to a message box.
    void setInteractive(bool interactive) { m_interactive = interactive; }

Q_SIGNALS:
    /// A load started by openFile() or openDemo() ended; `error` is empty on success.
    void loadFinished(bool ok, const QString& error);

private:
    void createActions();
    void startLoading(const QString& title, std::function<Volume()> load);
    void loadingFinished();

    /// What a background load gives back: a volume, or the error that stopped it.
    struct LoadResult {
        std::shared_ptr<Volume> volume;
        QString error;
    };

    VolumeInfoWidget* m_info;
    QFutureWatcher<LoadResult>* m_loader;
    QString m_loadingTitle;
    bool m_interactive = true;
    std::shared_ptr<Volume> m_volume;
};

} // namespace slabcast
