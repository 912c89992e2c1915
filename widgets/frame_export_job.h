// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/boundary_surface.h"
#include "data/volume.h"
#include "export_frame_dialog.h"
#include "model/camera.h"
#include "model/transfer_function.h"
#include "pipeline/frame_pipeline.h"
#include "render/compositor_settings.h"

#include <QObject>
#include <QString>

#include <atomic>
#include <cstddef>
#include <memory>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

class QProgressDialog;
class QWidget;

namespace slabcast {

/// The view an export renders: an immutable snapshot of what the workbench shows (a Session's picture with
/// its data), copied into the job so that the GUI may change meanwhile.
struct ExportScene {
    std::vector<std::shared_ptr<const Volume>> levels; ///< the hierarchy, 0 = finest (one entry for a plain file)
    std::size_t field = 0;                             ///< index into the level's fields
    Camera camera;
    TransferFunction transferFunction;
    PipelineSettings pipeline;       ///< slicing, boundary, clip box, threads
    CompositorSettings compositor;   ///< classification, background and threads; the size is the request's
    bool boundingBoxWireframe = false;
    bool clipBoxWireframe = false;
    /// The data's boundary surface for the occupancy (ImageCompositor::setBoundary); null: off.
    std::shared_ptr<const BoundarySurface> boundary;
    std::string dataName;            ///< slabcast.data attribute; empty: the level's sourcePath
    std::string version;             ///< slabcast.version; empty: QCoreApplication::applicationVersion()
};

/// Runs one File > Export Frame on a worker thread: its own FramePipeline and compositor (the CPU one, or
/// the GL one in an OffscreenGl context created and made current on the worker thread, falling back to the
/// CPU one, with a note in the message, when no GL 3.3 context can be had there), through the same
/// exportFrameExr() as slabcast-cli render, with the same EXR attributes (exrFrameAttributes).
///
/// Signals are emitted from the worker thread: connected normally (queued) they arrive on the receiver's
/// thread. progress(done, total) after each tile; finished(ok, message, seconds) once at the end, with
/// message "cancelled" after cancel() (then no file is written and a previous one is kept) and the error's
/// text after a failure. Do not delete the job from a direct connection to its own signals.
class FrameExportJob : public QObject {
    Q_OBJECT
  public:
    explicit FrameExportJob(QObject* parent = nullptr);
    /// Cancels a running export and waits for it.
    ~FrameExportJob() override;

    /// Starts the export of `scene` as `request` asks. Throws Error when an export is running, RangeError
    /// for no levels, a null level, a level outside [0, levels), a field outside [0, fields), a side
    /// outside [1, 65536] or an empty path. Anything else (IO, GL, pipeline) is reported by finished().
    void start(ExportScene scene, ExportRequest request);
    /// Asks the running export to stop between tiles (or inside the pipeline); no-op when none runs.
    /// Thread-safe.
    void cancel();
    /// True from start() until just before finished() is emitted.
    bool isRunning() const { return m_running.load(); }
    /// Blocks until the worker thread has ended (tests, shutdown).
    void wait();

  Q_SIGNALS:
    void progress(int done, int total);
    /// Within the tile being drawn (after `done` of `total`): the share of it composited, in [0, 1], after
    /// each slab (a frame of one large tile moves the bar before it ends).
    void tileProgress(int done, int total, double fraction);
    void finished(bool ok, const QString& message, double seconds);

  private:
    void run(ExportScene scene, ExportRequest request, std::stop_token stop);

    std::jthread m_thread;
    std::atomic<bool> m_running{false};
};

/// A modal-less progress dialog for `job`: its bar follows progress(), Cancel calls job.cancel(), and it
/// closes and deletes itself when the job finishes. Call before job.start().
QProgressDialog* makeExportProgressDialog(FrameExportJob& job, QWidget* parent);

} // namespace slabcast
