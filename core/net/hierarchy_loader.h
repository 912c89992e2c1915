// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/boundary_surface.h"
#include "data/volume.h"

#include <QFuture>
#include <QObject>
#include <QString>

#include <atomic>
#include <memory>

class QNetworkAccessManager;
class QNetworkReply;

namespace slabcast {

class HierarchyStreamReader;

/// Loads a `.slabh` hierarchy progressively from a local file or an http:// or https:// URL (the paper's
/// thin-band case): boundaryReady() is emitted as soon as the data's boundary surface has arrived (it comes
/// first in the file), levelReady() for the coarsest level as soon as its block has arrived, and for each
/// finer level the moment its block is complete, so a viewer draws long before the transfer ends, and draws
/// the coarsest level with the data's shape. The order is headerReady, boundaryReady (version-2 files only),
/// levelReady coarsest first, finished; nothing follows finished.
/// Files are read on a worker thread; network replies are parsed as they arrive. Signals are delivered on
/// the thread that owns the loader.
class HierarchyLoader : public QObject {
    Q_OBJECT

  public:
    explicit HierarchyLoader(QObject* parent = nullptr);
    ~HierarchyLoader() override;

    /// Starts loading `pathOrUrl` (a path, a file:// URL, or an http(s) URL), cancelling a load in progress.
    void load(const QString& pathOrUrl);
    /// Stops the current load; finished(false, "cancelled") follows. Levels already delivered stay valid.
    void cancel();
    /// An HTTP transfer that delivers no byte for this long fails (default 30 s).
    void setStallTimeout(int milliseconds) { m_stallTimeoutMs = milliseconds; }
    bool isLoading() const { return m_loading; }

  Q_SIGNALS:
    /// The header arrived: `levels` levels, `totalBytes` in the complete file.
    void headerReady(int levels, qint64 totalBytes);
    /// The data's boundary surface is complete, before any levelReady(). `surface` may be empty (source None:
    /// the file says there is none). Not emitted for a version-1 file, which stores no surface.
    void boundaryReady(std::shared_ptr<const slabcast::BoundarySurface> surface);
    /// Level `coarseIndex` (0 = coarsest) is complete; `level` is its own finalized Volume.
    void levelReady(int coarseIndex, std::shared_ptr<const slabcast::Volume> level);
    void progress(qint64 received, qint64 total);
    /// The load ended: `complete` when every level arrived. `message` is empty, a warning (a truncated file:
    /// which levels are missing), or the error (naming the source and what was wrong).
    void finished(bool complete, const QString& message);

  private:
    void loadFile(const QString& path);
    void loadUrl(const QString& url);
    void onNetworkData();
    void onNetworkFinished();
    void emitNewLevels(std::size_t before);
    void end(bool complete, const QString& message);

    QNetworkAccessManager* m_network = nullptr;
    QNetworkReply* m_reply = nullptr;
    std::unique_ptr<HierarchyStreamReader> m_reader;
    std::shared_ptr<std::atomic<bool>> m_cancelFile;
    QFuture<void> m_fileTask; ///< the file reader; the destructor waits for it (it posts to this object)
    bool m_headerSent = false;
    bool m_boundarySent = false;
    bool m_loading = false;
    int m_stallTimeoutMs = 30000;
    quint64 m_generation = 0; ///< ignores signals of a superseded file load
};

} // namespace slabcast

Q_DECLARE_METATYPE(std::shared_ptr<const slabcast::Volume>)
Q_DECLARE_METATYPE(std::shared_ptr<const slabcast::BoundarySurface>)
