// SPDX-License-Identifier: BSD-3-Clause
#include "frame_export_job.h"

#include "data/boundary_surface.h"
#include "data/error.h"
#include "render/cpu_compositor.h"
#include "render/frame_attributes.h"
#include "render/frame_export.h"
#include "render/gl_compositor.h"

#include <QCoreApplication>
#include <QGuiApplication>
#include <QProgressDialog>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>

namespace slabcast {

FrameExportJob::FrameExportJob(QObject* parent) : QObject(parent) {}

FrameExportJob::~FrameExportJob() {
    cancel();
    wait();
}

void FrameExportJob::start(ExportScene scene, ExportRequest request) {
    if (m_running.load()) throw Error("an export is already running");
    if (scene.levels.empty()) throw RangeError("no level to export");
    if (request.level < 0 || std::size_t(request.level) >= scene.levels.size())
        throw RangeError("level " + std::to_string(request.level) + " outside [0, " +
                         std::to_string(scene.levels.size()) + ")");
    const auto& volume = scene.levels[std::size_t(request.level)];
    if (!volume) throw RangeError("level " + std::to_string(request.level) + " is not loaded");
    if (scene.field >= volume->fields.size())
        throw RangeError("field " + std::to_string(scene.field) + " outside [0, " +
                         std::to_string(volume->fields.size()) + ")");
    if (request.width < 1 || request.width > ExportFrameDialog::kMaxSide || request.height < 1 ||
        request.height > ExportFrameDialog::kMaxSide)
        throw RangeError("export size " + std::to_string(request.width) + "x" + std::to_string(request.height) +
                         " outside [1, 65536] per side");
    if (request.path.empty()) throw RangeError("no output path given");
    if (scene.version.empty()) scene.version = QCoreApplication::applicationVersion().toStdString();
    if (m_thread.joinable()) m_thread.join(); // the previous export, past its finished() signal
    m_running.store(true);
    m_thread = std::jthread([this, scene = std::move(scene), request = std::move(request)](
                                std::stop_token stop) mutable { run(std::move(scene), std::move(request), stop); });
}

void FrameExportJob::cancel() {
    if (m_thread.joinable()) m_thread.request_stop();
}

void FrameExportJob::wait() {
    if (m_thread.joinable() && m_thread.get_id() != std::this_thread::get_id()) m_thread.join();
}

void FrameExportJob::run(ExportScene scene, ExportRequest request, std::stop_token stop) {
    const auto t0 = std::chrono::steady_clock::now();
    bool ok = false;
    QString message;
    try {
        const std::shared_ptr<const Volume> volume = scene.levels[std::size_t(request.level)];
        const auto table = std::make_shared<const TransferTable>(scene.transferFunction);
        FramePipeline pipeline;
        pipeline.setSettings(scene.pipeline);
        pipeline.setVolume(volume, scene.field);
        pipeline.setTransferTable(table);

        // Declared before the compositor: the GL compositor frees its objects in its destructor, which
        // needs this context current on this thread.
        std::unique_ptr<OffscreenGl> context;
        std::unique_ptr<ImageCompositor> compositor;
        QString note;
        if (request.compositor == ExportCompositor::Gl) {
            std::string why;
            if (!qobject_cast<QGuiApplication*>(QCoreApplication::instance())) {
                why = "no GUI application";
            } else {
                context = std::make_unique<OffscreenGl>();
                if (context->create()) {
                    try {
                        auto gl = std::make_unique<GlCompositor>();
                        gl->initialize();
                        compositor = std::move(gl);
                    } catch (const std::exception& e) {
                        why = e.what();
                    }
                } else {
                    why = context->reason();
                }
            }
            if (!compositor)
                note = tr("OpenGL was not available on the export thread (%1): exported with the CPU compositor")
                           .arg(QString::fromStdString(why));
        }
        if (!compositor) compositor = std::make_unique<CpuCompositor>();
        CompositorSettings cs = scene.compositor;
        cs.width = std::min(request.width, 1024);
        cs.height = std::min(request.height, 1024);
        cs.frameWidth = cs.frameHeight = cs.regionX = cs.regionY = 0;
        compositor->setSettings(cs);
        compositor->setTransferTable(table);
        compositor->setWireframes(scene.boundingBoxWireframe, scene.clipBoxWireframe);
        compositor->setBoundary(scene.boundary);

        ExrWriteOptions exr = request.exrOptions();
        exr.attributes = exrFrameAttributes(scene.camera, scene.transferFunction, *volume, scene.field,
                                            std::size_t(request.level), scene.pipeline.clipBox, compositor->name(),
                                            scene.version);
        if (!scene.dataName.empty())
            for (auto& [key, value] : exr.attributes)
                if (key == "slabcast.data") value = scene.dataName;
        exr.attributes.emplace_back("slabcast.occupancy", occupancyDescription(scene.boundary.get()));
        const FrameExportResult result = exportFrameExr(
            pipeline, *compositor, scene.camera, request.width, request.height, request.path, exr, request.tiling,
            [this](int done, int total) { Q_EMIT progress(done, total); }, stop,
            [this](int done, int total, double fraction) { Q_EMIT tileProgress(done, total, fraction); });
        const QString compositorName = QString::fromStdString(compositor->name());
        compositor.reset();
        context.reset();
        if (result.complete) {
            ok = true;
            message = tr("Wrote %1 (%2 \u00d7 %3, %n tile(s), %4)", "", result.tiles)
                          .arg(QString::fromStdString(request.path.string()))
                          .arg(request.width)
                          .arg(request.height)
                          .arg(compositorName);
            if (!note.isEmpty()) message += QStringLiteral("\n") + note;
        } else {
            message = QStringLiteral("cancelled");
        }
    } catch (const std::exception& e) {
        message = QString::fromStdString(e.what());
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    m_running.store(false);
    Q_EMIT finished(ok, message, seconds);
}

QProgressDialog* makeExportProgressDialog(FrameExportJob& job, QWidget* parent) {
    auto* dialog = new QProgressDialog(FrameExportJob::tr("Exporting the frame\u2026"), FrameExportJob::tr("Cancel"),
                                       0, 1, parent);
    dialog->setWindowTitle(FrameExportJob::tr("Export Frame"));
    dialog->setAutoClose(false);
    dialog->setAutoReset(false);
    dialog->setMinimumDuration(0);
    dialog->setValue(0);
    // Per mille of the whole frame: whole tiles, and the share of the tile being drawn.
    QObject::connect(&job, &FrameExportJob::progress, dialog, [dialog](int done, int total) {
        dialog->setMaximum(1000);
        dialog->setValue(total > 0 ? int(1000LL * done / total) : 0);
        dialog->setLabelText(FrameExportJob::tr("Exporting the frame: tile %1 of %2").arg(done).arg(total));
    });
    QObject::connect(&job, &FrameExportJob::tileProgress, dialog, [dialog](int done, int total, double fraction) {
        if (total <= 0) return;
        dialog->setMaximum(1000);
        dialog->setValue(std::max(dialog->value(), int(std::lround(1000.0 * (done + fraction) / total))));
        dialog->setLabelText(FrameExportJob::tr("Exporting the frame: tile %1 of %2").arg(done + 1).arg(total));
    });
    QObject::connect(dialog, &QProgressDialog::canceled, &job, &FrameExportJob::cancel);
    QObject::connect(&job, &FrameExportJob::finished, dialog, [dialog] {
        dialog->close();
        dialog->deleteLater();
    });
    return dialog;
}

} // namespace slabcast
