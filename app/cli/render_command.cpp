// SPDX-License-Identifier: BSD-3-Clause
#include "cli/render_command.h"

#include "cli/cli.h"
#include "cli/options.h"
#include "data/volume_summary.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy_file.h"
#include "io/exr_writer.h"
#include "io/volume_reader.h"
#include "model/transfer_function_io.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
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
         [--ortho] [--parallel-scale S] [--tf PRESET.json] [--log] [--unit-distance D]
         [--size WxH] [--compositor auto|gl|cpu] [--classification fragment|vertex]
         [--boundary hull|nearest|transparent] [--slabs N | --max-points-per-slab N]
         [--clip x0,y0,z0,x1,y1,z1] [--background r,g,b] [--bounds-box] [--clip-box]
         [--threads N] [--level N] [--float] [--compression zip|piz|none|...] [--tiled]
         [--q SOLUTION.q] -o OUT.exr|OUT.png
      Renders one frame. DATA is a file, a .slabh hierarchy (--level N, 0 the
      finest) or demo:halos / demo:marschner-lobb (with --points N). The transfer function is a ParaView preset (--tf) or a default
      ramp over the field's range (log scale with --log, or when the field spans
      more than 3 decades above 0). --compositor auto picks gl when a display is
      there, cpu otherwise. EXR: premultiplied linear RGBA, half by default;
      PNG: 8-bit sRGB over the background. Frames beyond the GL limit or 256 MiB
      are rendered in tiles and streamed to the EXR.
)";

namespace {

std::vector<double> numberList(const std::string& option, const std::string& text, std::size_t count) {
    std::vector<double> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        const auto v = TextScanner::parseDouble(item);
        if (!v || !std::isfinite(*v))
            throw UsageError("option " + option + " expects numbers separated by commas, got '" + text + "'");
        out.push_back(*v);
    }
    if (out.size() != count)
        throw UsageError("option " + option + " expects " + std::to_string(count) + " numbers, got " +
                         std::to_string(out.size()));
    return out;
}

// A hierarchy file gives its level `--level` (0 = finest); any other file only level 0.
Volume loadData(const std::string& data, const Parsed& p, std::size_t level, std::ostream& out) {
    if (data.rfind("demo:", 0) != 0 && looksLikeHierarchy(data)) {
        const Hierarchy h = readHierarchy(data);
        for (const std::string& w : h.warnings)
            out << "warning: " << w << "\n";
        if (level >= h.levelCount())
            throw RangeError("--level " + std::to_string(level) + " outside [0, " + std::to_string(h.levelCount() - 1) +
                             "]: " + data + " holds " + std::to_string(h.levelCount()) + " levels");
        Volume v = *h.levels[level];
        return v;
    }
    if (level != 0)
        throw UsageError("--level " + std::to_string(level) + ": " + data +
                         " is not a hierarchy; build one with slabcast-cli build");
    if (data.rfind("demo:", 0) == 0) {
        const auto scene = demoSceneFromName(data.substr(5));
        if (!scene) throw UsageError("unknown demo scene '" + data.substr(5) + "': expected halos or marschner-lobb");
        DemoOptions d;
        d.scene = *scene;
        d.points = std::size_t(integerOption(p, "--points", 200000, 4, 100000000));
        return generateDemoScene(d);
    }
    ReadOptions options;
    if (auto q = p.value("--q")) options.plot3dSolution = *q;
    options.keepCells = false;
    return readVolume(data, options);
}

Camera makeCamera(const Parsed& p, const Bounds& bounds) {
    const Projection projection = p.has("--ortho") ? Projection::Orthographic : Projection::Perspective;
    Camera camera;
    if (auto text = p.value("--camera")) {
        const std::vector<double> v = numberList("--camera", *text, 10);
        camera.eye = {v[0], v[1], v[2]};
        camera.centre = {v[3], v[4], v[5]};
        camera.up = {v[6], v[7], v[8]};
        camera.viewAngle = v[9];
        camera.projection = projection;
        camera.parallelScale = 0.5 * bounds.diagonal();
    } else {
        const std::string view = p.value("--view").value_or("iso");
        if (view == "iso") {
            camera = Camera::isometric(bounds, projection);
        } else {
            static const std::map<std::string, ViewAxis> axes = {
                {"+x", ViewAxis::PlusX}, {"-x", ViewAxis::MinusX}, {"+y", ViewAxis::PlusY},
                {"-y", ViewAxis::MinusY}, {"+z", ViewAxis::PlusZ}, {"-z", ViewAxis::MinusZ}};
            const auto it = axes.find(view);
            if (it == axes.end()) throw UsageError("unknown view '" + view + "': expected +x, -x, +y, -y, +z, -z or iso");
            camera = Camera::axisView(bounds, it->second, projection);
        }
    }
    if (auto s = p.value("--parallel-scale")) {
        const auto v = TextScanner::parseDouble(*s);
        if (!v) throw UsageError("option --parallel-scale expects a number, got '" + *s + "'");
        camera.parallelScale = *v;
    }
    camera.validate();
    return camera;
}

TransferFunction makeTransferFunction(const Parsed& p, const Field& field, const Bounds& bounds,
                                      std::ostream& out) {
    TransferFunction tf;
    if (auto path = p.value("--tf")) {
        ImportedTransferFunction in = readParaViewPreset(*path);
        for (const std::string& w : in.warnings)
            out << "warning: " << *path << ": " << w << "\n";
        tf = in.tf;
    } else {
        const FieldStats& st = field.stats;
        if (!std::isfinite(st.min))
            throw RangeError("field '" + field.name + "' has no finite value to base a transfer function on");
        tf.name = "Slabcast default";
        tf.colors = {{0.0, {0.230, 0.299, 0.754}}, {0.5, {0.865, 0.865, 0.865}}, {1.0, {0.706, 0.016, 0.150}}};
        tf.opacities = {{0.0, 0.0}, {1.0, 1.0}};
        tf.rangeMin = st.min;
        tf.rangeMax = st.max;
        const bool wide = st.minPositive > 0.0 && st.max > 1000.0 * st.minPositive;
        if (p.has("--log") || wide) {
            tf.scale = ScalarScale::Log;
            tf.rangeMin = st.minPositive;
            if (!(tf.rangeMin > 0.0)) throw RangeError("field '" + field.name + "' has no positive value for --log");
        }
        tf.unitDistance = bounds.diagonal() / 10.0;
    }
    if (auto u = p.value("--unit-distance")) {
        const auto v = TextScanner::parseDouble(*u);
        if (!v) throw UsageError("option --unit-distance expects a number, got '" + *u + "'");
        tf.unitDistance = *v;
    }
    if (!(tf.unitDistance > 0.0)) tf.unitDistance = 1.0;
    tf.validate();
    return tf;
}

std::pair<int, int> parseSize(const std::string& text) {
    const auto x = text.find('x');
    const auto w = x == std::string::npos ? std::nullopt : TextScanner::parseInt(text.substr(0, x));
    const auto h = x == std::string::npos ? std::nullopt : TextScanner::parseInt(text.substr(x + 1));
    if (!w || !h) throw UsageError("option --size expects WIDTHxHEIGHT, got '" + text + "'");
    if (*w < 1 || *w > 65536 || *h < 1 || *h > 65536)
        throw RangeError("size " + text + " outside [1, 65536] per side");
    return {int(*w), int(*h)};
}

ExrCompression compressionFromName(const std::string& name) {
    for (ExrCompression c : {ExrCompression::None, ExrCompression::Rle, ExrCompression::Zips, ExrCompression::Zip,
                             ExrCompression::Piz, ExrCompression::Pxr24, ExrCompression::B44, ExrCompression::B44a,
                             ExrCompression::Dwaa, ExrCompression::Dwab})
        if (name == exrCompressionName(c)) return c;
    throw UsageError("unknown compression '" + name + "': expected none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa or dwab");
}

float srgb(float linear) {
    const float c = std::clamp(linear, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

void writePng(const std::filesystem::path& path, const ImageRgba& flat) {
    QImage image(flat.width(), flat.height(), QImage::Format_RGB888);
    for (int row = 0; row < flat.height(); ++row) {
        uchar* line = image.scanLine(row);
        for (int col = 0; col < flat.width(); ++col) {
            const glm::vec4& p = flat.at(col, row);
            for (int c = 0; c < 3; ++c)
                line[3 * col + c] = uchar(std::lround(255.0f * srgb(p[c])));
        }
    }
    QSaveFile file(QString::fromStdString(path.string()));
    if (!file.open(QIODevice::WriteOnly) || !image.save(&file, "PNG") || !file.commit())
        throw IoError(path, "cannot write the PNG: " + file.errorString().toStdString());
}

std::string cameraText(const Camera& c) {
    std::ostringstream s;
    s.precision(17);
    s << "eye " << c.eye.x << "," << c.eye.y << "," << c.eye.z << " centre " << c.centre.x << "," << c.centre.y
      << "," << c.centre.z << " up " << c.up.x << "," << c.up.y << "," << c.up.z << " viewAngle " << c.viewAngle
      << " projection " << (c.projection == Projection::Perspective ? "perspective" : "orthographic")
      << " parallelScale " << c.parallelScale;
    return s.str();
}

std::string ms(double seconds) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(seconds < 0.01 ? 2 : 1) << 1e3 * seconds << " ms";
    return s.str();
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
                            "-o", "--output"},
                           {"--ortho", "--log", "--bounds-box", "--clip-box", "--float", "--tiled"});
    if (p.positional.size() != 1) throw UsageError("render takes one DATA file (or demo:halos)");
    const auto output = p.value("-o") ? p.value("-o") : p.value("--output");
    if (!output) throw UsageError("render needs -o OUT.exr or -o OUT.png");
    const std::filesystem::path outPath = *output;
    std::string extension = outPath.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
    if (extension != ".exr" && extension != ".png")
        throw UsageError("output '" + *output + "' must end in .exr or .png");
    const auto level = std::size_t(integerOption(p, "--level", 0, 0, 64));

    // Everything that can be checked before the data is read.
    const auto [width, height] = parseSize(p.value("--size").value_or("1024x768"));
    const std::string compositorName = p.value("--compositor").value_or("auto");
    if (compositorName != "auto" && compositorName != "gl" && compositorName != "cpu")
        throw UsageError("unknown compositor '" + compositorName + "': expected auto, gl or cpu");
    CompositorSettings cs;
    cs.width = std::min(width, 1024);
    cs.height = std::min(height, 1024);
    const std::string classification = p.value("--classification").value_or("fragment");
    if (classification == "vertex") cs.classification = Classification::PerVertex;
    else if (classification != "fragment")
        throw UsageError("unknown classification '" + classification + "': expected fragment or vertex");
    if (auto bg = p.value("--background")) {
        const std::vector<double> v = numberList("--background", *bg, 3);
        cs.background = {v[0], v[1], v[2]};
    } else {
        cs.background = {0.1, 0.1, 0.1};
    }
    cs.threads = int(integerOption(p, "--threads", 0, 0, 256));
    PipelineSettings ps;
    ps.threads = cs.threads;
    const std::string boundary = p.value("--boundary").value_or("hull");
    if (boundary == "nearest") ps.boundary = BoundaryMode::Nearest;
    else if (boundary == "transparent") ps.boundary = BoundaryMode::Transparent;
    else if (boundary != "hull") throw UsageError("unknown boundary '" + boundary + "': expected hull, nearest or transparent");
    if (p.value("--max-points-per-slab")) {
        ps.slicing.maxPointsPerSlab = std::size_t(integerOption(p, "--max-points-per-slab", 10000, 16, 10000000));
    } else {
        ps.slicing.targetSlabCount = int(integerOption(p, "--slabs", 100, 1, 1000000));
    }
    if (auto clip = p.value("--clip")) {
        const std::vector<double> v = numberList("--clip", *clip, 6);
        ps.clipBox = Bounds{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    }
    ps.validate();
    ExrWriteOptions exr;
    exr.pixelType = p.has("--float") ? ExrPixelType::Float : ExrPixelType::Half;
    exr.compression = compressionFromName(p.value("--compression").value_or("zip"));
    exr.tiled = p.has("--tiled");

    const auto t0 = std::chrono::steady_clock::now();
    const auto volume = std::make_shared<const Volume>(loadData(p.positional[0], p, level, out));
    const double loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (volume->fields.empty()) throw RangeError(p.positional[0] + " has no point field to render");
    std::size_t field = 0;
    if (auto name = p.value("--field")) {
        const Field* f = volume->findField(*name);
        if (!f) {
            std::string names;
            for (const Field& x : volume->fields)
                names += (names.empty() ? "" : ", ") + x.name;
            throw UsageError("no field '" + *name + "' in " + p.positional[0] + " (fields: " + names + ")");
        }
        field = std::size_t(f - volume->fields.data());
    }
    const Camera camera = makeCamera(p, volume->bounds());
    const TransferFunction tf = makeTransferFunction(p, volume->fields[field], volume->bounds(), out);
    const auto table = std::make_shared<const TransferTable>(tf);

    FramePipeline pipeline;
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
    compositor->setWireframes(p.has("--bounds-box"), p.has("--clip-box"));
    compositor->setSettings(cs);
    compositor->setTransferTable(table);

    out << "Rendering " << p.positional[0] << " (field '" << volume->fields[field].name << "', "
        << withThousands(volume->pointCount()) << " points, read in " << ms(loadSeconds) << ") at " << width << "x"
        << height << " with " << compositor->name() << why << "\n";

    const auto r0 = std::chrono::steady_clock::now();
    FrameExportResult result;
    double writeSeconds = 0.0;
    if (extension == ".exr") {
        exr.attributes = {{"slabcast.version", SLABCAST_VERSION},
                          {"slabcast.camera", cameraText(camera)},
                          {"slabcast.transferFunction", tf.name},
                          {"slabcast.transferFunctionHash", transferFunctionHash(tf)},
                          {"slabcast.data", volume->sourcePath},
                          {"slabcast.field", volume->fields[field].name},
                          {"slabcast.level", std::to_string(level)},
                          {"slabcast.compositor", compositor->name()}};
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
