// SPDX-License-Identifier: BSD-3-Clause
// Slabcast's side of the benchmark against ParaView (tests/bench/paraview_bench.sh drives it): the time of a
// new view of a hierarchy's finest level and of the level the workbench's Auto draws, with the GL and the
// CPU compositor, and the error of every renderer's picture — ours and ParaView's — against the exact
// reference of the same session. Prints markdown table rows, and a summary of the speed ratios.
//
//   paraview_bench SESSION.slabcast HIERARCHY.slabh REFERENCE.exr --name NAME [--frames N] [--budget-ms 33]
//                  [--paraview RESULT.json]... [--images FOLDER] [--summary FILE]
// Also prints (stderr) where each Slabcast row's new view spent its time, and writes its float image as EXR
// beside the PNGs in FOLDER (to compare two builds exactly).
//
// A new view: the camera turned about its up vector through the centre by 360/N degrees (as the pvpython
// side's camera.Azimuth), so every frame transforms, slices, meshes and composites again; time until the
// image is in memory (pipeline.render + readImage: for GL that waits for llvmpipe to finish), median of N.
// "first" is the first frame of a fresh pipeline and compositor with that level. The Auto level is chosen by
// the workbench's own function, chooseAutoLevel (core/model/level_choice.h), from per-level frame times measured
// as the workbench measures them — the slab pipeline into a consumer that copies the meshes, as the viewport's
// worker does (compositing excluded) — here the median of three new views per level instead of the last one.
// Error: the RMSE over r, g, b in 1/255 of the picture (ours quantized to 8 bits, like a PNG), both flattened
// over the session's background, against the reference flattened the same way; the interop test's metric
// (compare_png_exr). PSNR = 20 log10(255 / RMSE).
#include "data/boundary_surface.h"
#include "bench_support.h"
#include "gl_bench_support.h"
#include "data/error.h"
#include "data/volume_summary.h"
#include "hierarchy/hierarchy_file.h"
#include "io/exr_writer.h"
#include "model/level_choice.h"
#include "model/session.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
#include "render/gl_compositor.h"

#include <QFile>
#include <QGuiApplication>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

using namespace slabcast;
using namespace slabcast::bench;

namespace {

// Copies every slab's mesh, as the workbench's Viewport::Worker buffers a frame for the GUI thread.
class BufferingConsumer : public SlabConsumer {
  public:
    void beginFrame(const FrameInfo&) override { m_count = 0; }
    void consumeSlab(const MeshedSlab& slab) override {
        if (m_count == m_slabs.size()) m_slabs.emplace_back();
        Buffered& b = m_slabs[m_count++];
        b.positions.assign(slab.positions.begin(), slab.positions.end());
        b.values.assign(slab.values.begin(), slab.values.end());
        b.triangles.assign(slab.triangles.begin(), slab.triangles.end());
    }
    void endFrame(bool) override {}

  private:
    struct Buffered {
        std::vector<glm::vec2> positions;
        std::vector<float> values;
        std::vector<std::uint32_t> triangles;
    };
    std::vector<Buffered> m_slabs;
    std::size_t m_count = 0;
};

// `camera` turned by `degrees` about its up vector through its centre (vtkCamera::Azimuth).
Camera azimuth(Camera camera, double degrees) {
    const glm::dmat4 r = glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::normalize(camera.up));
    camera.eye = camera.centre + glm::dvec3(r * glm::dvec4(camera.eye - camera.centre, 0.0));
    return camera;
}

struct Error255 {
    double rmse = std::nan("");
    double psnr = std::nan("");
};

Error255 makeError(double sumSquares, std::size_t values) {
    Error255 e;
    e.rmse = std::sqrt(sumSquares / double(values));
    e.psnr = e.rmse > 0.0 ? 20.0 * std::log10(255.0 / e.rmse) : INFINITY;
    return e;
}

std::uint8_t to8(float v) { return std::uint8_t(std::lround(255.0f * std::clamp(v, 0.0f, 1.0f))); }

// Our premultiplied image against the flattened reference.
Error255 errorOf(const ImageRgba& ours, const ImageRgba& referenceFlat, const glm::dvec3& background) {
    const ImageRgba flat = ours.flattenOver(background);
    double sum = 0.0;
    for (std::size_t i = 0; i < flat.pixelCount(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double d = to8(flat.pixels()[i][c]) - 255.0 * referenceFlat.pixels()[i][c];
            sum += d * d;
        }
    return makeError(sum, 3 * flat.pixelCount());
}

// Another renderer's 8-bit PNG against the flattened reference (compare_png_exr's metric).
std::optional<Error255> errorOf(const QString& png, const ImageRgba& referenceFlat) {
    QImage other(png);
    if (other.isNull() || other.width() != referenceFlat.width() || other.height() != referenceFlat.height())
        return std::nullopt;
    other = other.convertToFormat(QImage::Format_RGB888);
    double sum = 0.0;
    for (int row = 0; row < other.height(); ++row)
        for (int col = 0; col < other.width(); ++col) {
            const QRgb q = other.pixel(col, row);
            const glm::vec4 p = referenceFlat.at(col, row);
            const double d[3] = {qRed(q) - 255.0 * p.x, qGreen(q) - 255.0 * p.y, qBlue(q) - 255.0 * p.z};
            for (double e : d) sum += e * e;
        }
    return makeError(sum, 3 * referenceFlat.pixelCount());
}

// The flattened linear values as an 8-bit PNG, exactly what the error compares (no sRGB encoding).
void writeComparedPng(const ImageRgba& flat, const std::filesystem::path& path) {
    QImage image(flat.width(), flat.height(), QImage::Format_RGB888);
    for (int row = 0; row < flat.height(); ++row)
        for (int col = 0; col < flat.width(); ++col) {
            const glm::vec4 p = flat.at(col, row);
            image.setPixel(col, row, qRgb(to8(p.x), to8(p.y), to8(p.z)));
        }
    image.save(QString::fromStdString(path.string()));
}

struct Timing {
    double first = 0.0;
    std::vector<double> frames;
    std::size_t triangles = 0;
    ImageRgba image; ///< of the session's camera
    // Per new view, where its time went (FrameStats and the compositor's occupancy timer): medians printed.
    std::vector<double> transform, slice, mesh, cull, consume, occupancy, read;
};

// `pipeline` set up for `level` as the session draws it (slicing, boundary, clip box, field, table, and the
// occupancy's polygons when the compositor has the data's boundary surface).
void configure(FramePipeline& pipeline, const std::shared_ptr<const Volume>& level, std::size_t field,
               const Session& s, const std::shared_ptr<const TransferTable>& table, bool occupancy) {
    PipelineSettings ps;
    ps.slicing = s.slicing;
    ps.boundary = s.boundary;
    ps.clipBox = s.clipBox;
    ps.coverSlabDepth = occupancy; // the compositor trims each slab's mesh to the data
    pipeline.setSettings(ps);
    pipeline.setVolume(level, field);
    pipeline.setTransferTable(table);
}

// A fresh pipeline on `level`: the first frame, `frames` new views, then the session's view for the error.
Timing timeLevel(const std::shared_ptr<const Volume>& level, std::size_t field, const Session& s,
                 const std::shared_ptr<const TransferTable>& table, ImageCompositor& compositor, int frames,
                 bool occupancy) {
    FramePipeline pipeline;
    configure(pipeline, level, field, s, table, occupancy);
    Timing t;
    ImageRgba image;
    auto frame = [&](const Camera& camera) {
        const auto t0 = Clock::now();
        const FrameStats stats = pipeline.render(camera, compositor);
        const auto t1 = Clock::now();
        compositor.readImage(image);
        t.triangles = stats.triangles;
        const double seconds = secondsSince(t0);
        t.transform.push_back(stats.transformSeconds);
        t.slice.push_back(stats.sliceSeconds);
        t.mesh.push_back(stats.meshSeconds);
        t.cull.push_back(stats.cullSeconds);
        t.consume.push_back(stats.consumeSeconds);
        t.occupancy.push_back(compositor.occupancyStats().seconds);
        t.read.push_back(secondsSince(t1));
        return seconds;
    };
    t.first = frame(azimuth(s.camera, 180.0 / frames)); // not a view the loop draws
    for (auto* v : {&t.transform, &t.slice, &t.mesh, &t.cull, &t.consume, &t.occupancy, &t.read}) v->clear();
    for (int i = 1; i <= frames; ++i)
        t.frames.push_back(frame(azimuth(s.camera, 360.0 * i / frames)));
    for (auto* v : {&t.transform, &t.slice, &t.mesh, &t.cull, &t.consume, &t.occupancy, &t.read})
        v->resize(std::size_t(frames));
    frame(azimuth(s.camera, 0.5)); // the session's own view must be new to the pipeline too
    frame(s.camera);
    t.image = image;
    return t;
}

std::string msText(double seconds) {
    char b[32];
    std::snprintf(b, sizeof b, seconds < 0.1 ? "%.1f" : "%.0f", 1e3 * seconds);
    return b;
}

std::string spread(const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return msText(*lo) + "-" + msText(*hi);
}

std::string fixed(double v, int digits) {
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: paraview_bench SESSION HIERARCHY REFERENCE.exr --name NAME [--frames N] "
                             "[--budget-ms B] [--paraview RESULT.json]... [--images DIR] [--summary FILE]\n");
        return 2;
    }
    int frames = 5;
    double budgetMs = 33.0; // the level dock's default budget
    std::string name = "data";
    std::vector<std::string> paraview;
    std::optional<std::filesystem::path> images, summary;
    for (int i = 4; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--frames") frames = std::max(1, std::atoi(argv[i + 1]));
        else if (a == "--budget-ms") budgetMs = std::atof(argv[i + 1]);
        else if (a == "--name") name = argv[i + 1];
        else if (a == "--paraview") paraview.push_back(argv[i + 1]);
        else if (a == "--images") images = argv[i + 1];
        else if (a == "--summary") summary = argv[i + 1];
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    try {
        const Session s = loadSession(argv[1]).session;
        const Hierarchy h = readHierarchy(argv[2]);
        const ImageRgba reference = readExr(argv[3]).flattenOver(s.background);
        if (reference.width() != s.width || reference.height() != s.height)
            throw Error("the reference is not of the session's size");
        const Field* f = s.field.empty() ? &h.levels[0]->fields[0] : h.levels[0]->findField(s.field);
        if (!f) throw Error("field '" + s.field + "' is not in the hierarchy");
        const std::size_t field = std::size_t(f - h.levels[0]->fields.data());
        const auto table = std::make_shared<const TransferTable>(s.transferFunction);
        // The session's occupancy with the surface the hierarchy stores (a version-1 file: the finest level's hull).
        std::shared_ptr<const BoundarySurface> surface;
        if (s.occupancy)
            surface = h.boundary && h.boundary->usable()
                          ? h.boundary
                          : std::make_shared<const BoundarySurface>(convexHullOfPoints(*h.levels[0]));
        const bool occupancy = surface && surface->usable();

        // The workbench's Auto: per-level frame times as its worker measures them, then its own choice.
        std::vector<double> levelSeconds;
        std::vector<std::size_t> levelPoints;
        for (const auto& level : h.levels) {
            FramePipeline pipeline;
            configure(pipeline, level, field, s, table, occupancy);
            BufferingConsumer buffer;
            std::vector<double> times;
            for (int i = 0; i < 4; ++i) {
                const FrameStats st = pipeline.render(azimuth(s.camera, 7.0 * i), buffer);
                if (i > 0) times.push_back(st.totalSeconds); // the first frame allocates
            }
            levelSeconds.push_back(median(times));
            levelPoints.push_back(level->pointCount());
        }
        const int autoLevel = chooseAutoLevel(levelSeconds, levelPoints, budgetMs / 1e3);
        std::fprintf(stderr, "%s: levels (points: workbench frame time, no compositing):", name.c_str());
        for (std::size_t k = 0; k < levelPoints.size(); ++k)
            std::fprintf(stderr, " %zu: %zu: %s ms;", k, levelPoints[k], msText(levelSeconds[k]).c_str());
        std::fprintf(stderr, " Auto at %.0f ms: level %d\n", budgetMs, autoLevel);

        BenchGl benchGl(argc, argv);
        std::unique_ptr<GlCompositor>& gl = benchGl.gl;
        if (gl) std::fprintf(stderr, "%s: Slabcast's GL compositor: %s\n", name.c_str(), gl->renderer().c_str());
        else std::fprintf(stderr, "no GL context (%s): CPU compositor only\n", benchGl.reason.c_str());
        CompositorSettings cs;
        cs.width = s.width;
        cs.height = s.height;
        cs.classification = s.classification;
        cs.background = s.background;
        CpuCompositor cpu(cs);
        cpu.setTransferTable(table);
        cpu.setBoundary(occupancy ? surface : nullptr);
        if (gl) {
            gl->setSettings(cs);
            gl->setTransferTable(table);
            gl->setBoundary(occupancy ? surface : nullptr);
        }

        struct Row {
            std::string renderer, drawn;
            double first = 0.0, frame = 0.0;
            std::string spread;
            Error255 error;
        };
        std::vector<Row> rows;
        std::optional<double> finestGl, finestCpu;
        Error255 finestError;
        for (const auto& pvPath : paraview) {
            QFile file(QString::fromStdString(pvPath));
            if (!file.open(QIODevice::ReadOnly)) throw Error("cannot read " + pvPath);
            const QJsonObject o = QJsonDocument::fromJson(file.readAll()).object();
            Row r;
            r.renderer = "ParaView " + o["version"].toString().section(' ', 2).toStdString() + " `" +
                         o["mapper"].toString().toStdString() + "`";
            r.drawn = withThousands(std::size_t(o["cells"].toDouble())) + " tets";
            r.first = o["first_s"].toDouble();
            std::vector<double> t;
            for (const QJsonValue& v : o["frames_s"].toArray()) t.push_back(v.toDouble());
            r.frame = median(t);
            r.spread = spread(t);
            if (auto e = errorOf(o["png"].toString(), reference)) r.error = *e;
            rows.push_back(r);
        }
        const std::vector<int> levels = autoLevel == 0 ? std::vector<int>{0} : std::vector<int>{0, autoLevel};
        for (int level : levels) {
            for (ImageCompositor* c : {static_cast<ImageCompositor*>(gl.get()), static_cast<ImageCompositor*>(&cpu)}) {
                if (!c) continue;
                const Timing t = timeLevel(h.levels[std::size_t(level)], field, s, table, *c, frames, occupancy);
                Row r;
                const bool isGl = c == gl.get();
                r.renderer = std::string("Slabcast ") +
                             (level == 0 ? (autoLevel == 0 ? "finest level = Auto" : "finest level")
                                         : "Auto, level " + std::to_string(level)) +
                             (isGl ? ", GL (llvmpipe)" : ", CPU");
                r.drawn = withThousands(h.levels[std::size_t(level)]->pointCount()) + " points, " +
                          withThousands(t.triangles) + " triangles";
                r.first = t.first;
                r.frame = median(t.frames);
                r.spread = spread(t.frames);
                r.error = errorOf(t.image, reference, s.background);
                // Where a new view's time goes (medians; mesh and cull are summed over the pipeline's threads,
                // consume is the calling thread inside the compositor, occupancy pass included).
                std::fprintf(stderr,
                             "%s: %s: new view %s ms: transform %s, slice %s, mesh %s (all threads), cull %s, "
                             "composite %s (occupancy pass %s), read-back %s\n",
                             name.c_str(), r.renderer.c_str() + 9, msText(median(t.frames)).c_str(),
                             msText(median(t.transform)).c_str(), msText(median(t.slice)).c_str(),
                             msText(median(t.mesh)).c_str(), msText(median(t.cull)).c_str(),
                             msText(median(t.consume)).c_str(), msText(median(t.occupancy)).c_str(),
                             msText(median(t.read)).c_str());
                if (level == 0) {
                    (isGl ? finestGl : finestCpu) = r.frame;
                    if (isGl || !gl) finestError = r.error;
                }
                rows.push_back(r);
                if (images) {
                    const std::string stem = name + "_level" + std::to_string(level) + (isGl ? "_gl" : "_cpu");
                    writeComparedPng(t.image.flattenOver(s.background), *images / (stem + ".png"));
                    // The float image too, to compare two builds exactly (compare_images A.exr B.exr 0.1 0).
                    ExrWriteOptions exr;
                    exr.pixelType = ExrPixelType::Float;
                    writeExr(*images / (stem + ".exr"), t.image, exr);
                }
            }
        }
        if (images) writeComparedPng(reference, *images / (name + "_reference.png"));
        const double finest = finestGl ? *finestGl : *finestCpu;
        std::FILE* sum = summary ? std::fopen(summary->c_str(), "a") : nullptr;
        for (const Row& r : rows) {
            const bool pv = r.renderer.rfind("ParaView", 0) == 0;
            std::printf("| %s | %s | %s | %s | %s ms (%s) | %s | %s | %s |\n", name.c_str(), r.renderer.c_str(),
                        r.drawn.c_str(), msText(r.first).c_str(), msText(r.frame).c_str(), r.spread.c_str(),
                        fixed(r.frame / finest, r.frame / finest < 10 ? 2 : 1).c_str(), fixed(r.error.rmse, 2).c_str(),
                        fixed(r.error.psnr, 1).c_str());
            if (sum && pv) {
                std::fprintf(sum, "- %s: Slabcast's finest level is **%.1fx** faster than %s with the %s", name.c_str(),
                             r.frame / finest, r.renderer.c_str(),
                             finestGl ? "GL compositor on llvmpipe" : "CPU compositor (no GL context)");
                if (finestGl && finestCpu) std::fprintf(sum, ", %.1fx with the CPU compositor", r.frame / *finestCpu);
                std::fprintf(sum, "; RMSE %.2f /255 against Slabcast's %.2f\n", r.error.rmse, finestError.rmse);
            }
        }
        if (sum) std::fclose(sum);
        std::fflush(stdout);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "paraview_bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
