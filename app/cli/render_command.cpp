// SPDX-License-Identifier: BSD-3-Clause
#include "cli/render_command.h"

#include "cli/cli.h"
#include "cli/options.h"
#include "cli/render_setup.h"
#include "data/boundary_surface.h"
#include "model/session.h"
#include "data/volume_summary.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy_file.h"
#include "io/exr_writer.h"
#include "io/volume_reader.h"
#include "model/transfer_function_io.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
#include "render/frame_attributes.h"
#include "render/frame_export.h"
#include "render/gl_compositor.h"

#include <QGuiApplication>
#include <QImage>
#include <QSaveFile>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>

namespace slabcast::cli {

const char* const kRenderUsage = R"(  render DATA [--field F] [--view +x|-x|+y|-y|+z|-z|iso | --camera ex,ey,ez,cx,cy,cz,ux,uy,uz,angle]
         [--ortho] [--parallel-scale S] [--tf PRESET.json] [--log|--linear] [--unit-distance D]
         [--size WxH] [--compositor auto|gl|cpu] [--classification fragment|vertex]
         [--boundary hull|nearest|transparent] [--slabs N | --max-points-per-slab N]
         [--clip x0,y0,z0,x1,y1,z1] [--background r,g,b] [--bounds-box] [--clip-box]
         [--threads N] [--level N] [--float] [--compression zip|piz|none|...] [--tiled]
         [--occupancy on|off] [--surface auto|convex|concave[=ALPHA]] [--q SOLUTION.q]
         -o OUT.exr|OUT.png
      Renders one frame. DATA is a file, a .slabh hierarchy (--level N, 0 the
      finest) or demo:halos / demo:marschner-lobb / demo:boundary-layer (with --points N). The transfer function is a ParaView preset (--tf) or a default
      ramp over the field's range (log scale with --log, or when the field has
      no negative value and spans more than 3 decades above 0; --linear forces
      linear; "Scale:" says which and why). Without --field: the first field
      that varies (a constant field draws nothing, and is warned about). --compositor auto picks gl when a display is
      there, cpu otherwise. EXR: premultiplied RGBA in the transfer function's
      own colour values, not linearized (attribute slabcast.colorEncoding),
      half by default; PNG: those values over the background, 8-bit, no sRGB
      encode, as ParaView shows them. Frames beyond the GL limit or 256 MiB
      are rendered in tiles and streamed to the EXR. Occupancy (on unless the
      session or --occupancy off says otherwise): each slab counts only the part
      of its depth inside the data's boundary (its cells' outer faces, or a point
      cloud's convex hull), so silhouettes, holes, concavities and separate
      blocks keep their shape; off is the paper's method. --surface convex takes
      the points' convex hull even for data with cells; --surface concave their
      concave hull (CGAL's alpha shape: voids and notches of a point cloud stay
      empty), alpha a squared radius, by default (about 3-4 x the median
      nearest-neighbour spacing)^2; "Occupancy:" names the surface used. A
      SESSION's surface is used unless --surface overrides it, and
      --save-session records it.
      --boundary defaults to nearest (each slab covers the box's cut; the
      occupancy trims it to the data).
)";

namespace {

ExrCompression compressionFromName(const std::string& name) {
    for (ExrCompression c : {ExrCompression::None, ExrCompression::Rle, ExrCompression::Zips, ExrCompression::Zip,
                             ExrCompression::Piz, ExrCompression::Pxr24, ExrCompression::B44, ExrCompression::B44a,
                             ExrCompression::Dwaa, ExrCompression::Dwab})
        if (name == exrCompressionName(c)) return c;
    throw UsageError("unknown compression '" + name + "': expected none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa or dwab");
}

// A QGuiApplication for the GL path, made only when none exists (the CLI's main has none; tests may).
struct GuiApplication {
    GuiApplication() {
        if (!QCoreApplication::instance()) app = std::make_unique<QGuiApplication>(argc, argv);
    }
    int argc = 1;
    char name[13] = "slabcast-cli";
    char* argv[2] = {name, nullptr};
    std::unique_ptr<QGuiApplication> app;
};

} // namespace

int render(std::span<const std::string> args, std::ostream& out) {
    const Parsed p = parse(args,
                           {"--field", "--view", "--camera", "--parallel-scale", "--tf", "--unit-distance", "--size",
                            "--compositor", "--classification", "--boundary", "--slabs", "--max-points-per-slab",
                            "--clip", "--background", "--threads", "--level", "--compression", "--q", "--points",
                            "-o", "--output", "--save-session", "--occupancy", "--surface"},
                           {"--ortho", "--log", "--linear", "--bounds-box", "--clip-box", "--float", "--tiled"});
    if (p.positional.size() != 1) throw UsageError("render takes one DATA file (or demo:halos, or a SESSION)");
    const auto [outPath, extension] = imageOutput(p, "render");
    // A session gives everything; options given beside it override its values.
    const FrameArguments arguments = frameArguments(p, out);
    const std::optional<Session>& session = arguments.session;
    const std::string& data = arguments.data;
    const std::size_t level = arguments.level;
    const int width = arguments.width, height = arguments.height;
    const std::string compositorName = p.value("--compositor").value_or("auto");
    if (compositorName != "auto" && compositorName != "gl" && compositorName != "cpu")
        throw UsageError("unknown compositor '" + compositorName + "': expected auto, gl or cpu");
    const bool occupancy = occupancyOption(p, session);
    // --surface, else the session's; a bad --surface is an error even with the occupancy off.
    const SurfaceChoice surfaceChoice = surfaceOption(p, session);
    CompositorSettings cs;
    cs.width = std::min(width, 1024);
    cs.height = std::min(height, 1024);
    const std::string classification = p.value("--classification").value_or(
        session ? classificationName(session->classification) : std::string("fragment"));
    if (classification == "vertex") cs.classification = Classification::PerVertex;
    else if (classification != "fragment")
        throw UsageError("unknown classification '" + classification + "': expected fragment or vertex");
    if (auto bg = p.value("--background")) {
        const std::vector<double> v = numberList("--background", *bg, 3);
        cs.background = {v[0], v[1], v[2]};
    } else {
        cs.background = session ? session->background : glm::dvec3(0.1, 0.1, 0.1);
    }
    cs.threads = int(integerOption(p, "--threads", 0, 0, 256));
    PipelineSettings ps;
    ps.threads = cs.threads;
    const std::string boundary =
        p.value("--boundary").value_or(boundaryModeName(session ? session->boundary : Session{}.boundary));
    if (boundary != "hull" && boundary != "nearest" && boundary != "transparent")
        throw UsageError("unknown boundary '" + boundary + "': expected hull, nearest or transparent");
    ps.boundary = boundaryModeFromName(boundary);
    if (session && !p.value("--max-points-per-slab") && !p.value("--slabs")) {
        ps.slicing = session->slicing;
    } else if (p.value("--max-points-per-slab")) {
        ps.slicing.maxPointsPerSlab = std::size_t(integerOption(p, "--max-points-per-slab", 10000, 16, 10000000));
    } else {
        ps.slicing.targetSlabCount = int(integerOption(p, "--slabs", kDefaultTargetSlabCount, 1, 1000000));
    }
    if (auto clip = p.value("--clip")) {
        const std::vector<double> v = numberList("--clip", *clip, 6);
        ps.clipBox = Bounds{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    } else if (session) {
        ps.clipBox = session->clipBox;
    }
    ps.validate();
    ExrWriteOptions exr;
    exr.pixelType = p.has("--float") ? ExrPixelType::Float : ExrPixelType::Half;
    exr.compression = compressionFromName(p.value("--compression").value_or("zip"));
    exr.tiled = p.has("--tiled");

    const auto t0 = std::chrono::steady_clock::now();
    const bool demo = data.rfind("demo:", 0) == 0;
    if (session && !demo && !std::filesystem::exists(data))
        throw IoError(p.positional[0], "its data file " + data + " does not exist (moved?)");
    std::shared_ptr<const BoundarySurface> surface;
    const auto volume =
        std::make_shared<const Volume>(loadData(data, p, level, out, false, occupancy ? &surface : nullptr, surfaceChoice));
    const double loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::size_t field = fieldIndex(p, *volume, data);
    if (session && !p.value("--field") && !session->field.empty()) {
        const Field* f = volume->findField(session->field);
        if (!f) throw IoError(p.positional[0], "field '" + session->field + "' is not in " + data);
        field = std::size_t(f - volume->fields.data());
    }
    warnIfConstant(*volume, field, out);
    const Camera camera =
        session && !p.value("--view") && !p.value("--camera") ? session->camera : makeCamera(p, volume->bounds());
    const TransferFunction tf = session && !p.value("--tf") ? session->transferFunction
                                                             : makeTransferFunction(p, volume->fields[field],
                                                                                    volume->bounds(), out);
    if (session && !p.value("--tf")) out << "Scale:    " << scaleNote(tf, volume->fields[field], "the session's") << "\n";
    const auto table = std::make_shared<const TransferTable>(tf);

    FramePipeline pipeline;
    ps.coverSlabDepth = occupancy && surface && surface->usable(); // the occupancy trims each mesh to the data
    pipeline.setSettings(ps);
    pipeline.setVolume(volume, field);
    pipeline.setTransferTable(table);

    // The GL objects need their application and context: declared first, destroyed last.
    std::unique_ptr<GuiApplication> gui;
    std::unique_ptr<OffscreenGl> context;
    std::unique_ptr<ImageCompositor> compositor;
    const bool display = std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY");
    std::string why;
    if (compositorName == "gl" || (compositorName == "auto" && display)) {
        if (!display && compositorName == "gl")
            throw UsageError("--compositor gl needs a display (DISPLAY is not set); use --compositor cpu or xvfb-run");
        gui = std::make_unique<GuiApplication>();
        context = std::make_unique<OffscreenGl>();
        if (context->create()) {
            auto gl = std::make_unique<GlCompositor>();
            gl->initialize();
            compositor = std::move(gl);
        } else if (compositorName == "gl") {
            throw Error("--compositor gl: " + context->reason());
        } else {
            why = " (" + context->reason() + ")";
        }
    } else if (compositorName == "auto") {
        why = " (no display)";
    }
    if (!compositor) compositor = std::make_unique<CpuCompositor>();
    compositor->setBoundary(surface);
    const std::string occupancyNote =
        occupancy ? occupancyDescription(surface.get()) : std::string("off (the paper's method)");
    compositor->setWireframes(p.has("--bounds-box"), p.has("--clip-box"));
    compositor->setSettings(cs);
    compositor->setTransferTable(table);

    out << "Rendering " << data << " (field '" << volume->fields[field].name << "', "
        << withThousands(volume->pointCount()) << " points, read in " << ms(loadSeconds) << ") at " << width << "x"
        << height << " with " << compositor->name() << why << "\n"
        << "Occupancy: " << occupancyNote << "\n";

    if (auto sessionPath = p.value("--save-session")) {
        Session saved;
        // A demo scene is recorded with its options ("demo:halos?points=200000&seed=1"), so that the session
        // reproduces the frame.
        saved.dataFile = demo ? std::filesystem::path(volume->sourcePath) : std::filesystem::absolute(data);
        saved.field = volume->fields[field].name;
        saved.level = {false, int(level), 33.0, 0};
        saved.camera = camera;
        saved.transferFunction = tf;
        saved.clipBox = ps.clipBox;
        saved.slicing = ps.slicing;
        saved.boundary = ps.boundary;
        saved.classification = cs.classification;
        saved.occupancy = occupancy;
        saved.surface = surfaceChoice;
        saved.background = cs.background;
        saved.width = width;
        saved.height = height;
        saveSession(*sessionPath, saved);
        out << "Saved the session to " << *sessionPath << "\n";
    }

    const auto r0 = std::chrono::steady_clock::now();
    FrameExportResult result;
    double writeSeconds = 0.0;
    if (extension == ".exr") {
        exr.attributes = exrFrameAttributes(camera, tf, *volume, field, level, ps.clipBox, compositor->name(),
                                            SLABCAST_VERSION);
        exr.attributes.emplace_back("slabcast.occupancy", occupancyNote);
        result = exportFrameExr(pipeline, *compositor, camera, width, height, outPath, exr);
    } else {
        if (std::int64_t(width) * height > ImageRgba::kMaxImagePixels)
            throw RangeError("a PNG of " + std::to_string(width) + "x" + std::to_string(height) +
                             " does not fit in memory; write an EXR instead (streamed)");
        ImageRgba image = renderFrame(pipeline, *compositor, camera, width, height, {}, {}, {}, &result);
        const auto w0 = std::chrono::steady_clock::now();
        writePng(outPath, image.flattenOver(cs.background));
        writeSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    const FrameStats& s = result.tiles > 0 ? result.firstTile : FrameStats{};
    out << "transform " << ms(s.transformSeconds) << " | slice " << ms(s.sliceSeconds) << " | mesh "
        << ms(s.meshSeconds) << " | cull " << ms(s.cullSeconds) << " (worker times summed over " << s.threads
        << " thread" << (s.threads == 1 ? "" : "s") << ") | first tile " << ms(s.totalSeconds) << " | total "
        << ms(total) << (writeSeconds > 0 ? " (PNG written in " + ms(writeSeconds) + ")" : "") << "\n";
    out << withThousands(s.slabs) << " slabs, " << withThousands(s.triangles) << " triangles drawn, "
        << withThousands(s.culledTriangles) << " culled, " << result.tiles << " tile" << (result.tiles == 1 ? "" : "s")
        << "\nWrote " << outPath.string() << "\n";
    return kExitOk;
}

} // namespace slabcast::cli
