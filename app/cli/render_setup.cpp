// SPDX-License-Identifier: BSD-3-Clause
#include "cli/render_setup.h"

#include "data/error.h"
#include "data/volume_summary.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy_file.h"
#include "io/text_scanner.h"
#include "io/volume_reader.h"
#include "model/transfer_function_io.h"
#include "render/frame_attributes.h"

#include <QImage>
#include <QSaveFile>

#include <algorithm>
#include <tuple>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

namespace slabcast::cli {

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

SurfaceChoice surfaceOption(const Parsed& p, const std::optional<Session>& session) {
    const auto value = p.value("--surface");
    if (!value) return session ? session->surface : SurfaceChoice{};
    const std::string::size_type equals = value->find('=');
    const std::string name = value->substr(0, equals);
    const auto kind = surfaceKindFromName(name);
    if (!kind || (equals != std::string::npos && *kind != SurfaceChoice::Kind::Concave))
        throw UsageError("unknown surface '" + *value + "': expected auto, convex, concave or concave=ALPHA");
    SurfaceChoice choice;
    choice.kind = *kind;
    if (equals != std::string::npos) {
        const std::string text = value->substr(equals + 1);
        const auto alpha = TextScanner::parseDouble(text);
        if (!alpha) throw UsageError("--surface concave=ALPHA expects a number, got '" + text + "'");
        if (!(*alpha > 0.0) || !std::isfinite(*alpha))
            throw RangeError("--surface concave=" + text +
                             ": alpha outside (0, inf) (a squared radius in data units, as CGAL's alpha shapes)");
        choice.alpha = *alpha;
    }
    return choice;
}

BoundarySurface boundaryWithWarning(const Volume& volume, const SurfaceChoice& choice, std::ostream& out) {
    BoundarySurface surface = boundaryFor(volume, choice);
    if (surface.source == BoundarySurface::Source::ConcaveHull && !surface.usable())
        out << "warning: the concave hull with alpha " << surface.alpha
            << " has no tetrahedron inside (alpha below the points' spacing): the occupancy is off\n";
    return surface;
}

// A hierarchy file gives its level `--level` (0 = finest); any other file only level 0.
Volume loadData(const std::string& data, const Parsed& p, std::size_t level, std::ostream& out, bool keepCells,
                std::shared_ptr<const BoundarySurface>* boundary, const SurfaceChoice& surface) {
    if (data.rfind("demo:", 0) != 0 && looksLikeHierarchy(data)) {
        const Hierarchy h = readHierarchy(data);
        for (const std::string& w : h.warnings)
            out << "warning: " << w << "\n";
        // The file's numbering: a truncated file lacks its finest levels, and --level 0 must not draw level 1.
        const std::size_t all = h.levelCount() + h.missingFinest;
        if (level >= all)
            throw RangeError("--level " + std::to_string(level) + " outside [0, " + std::to_string(all - 1) +
                             "]: " + data + " holds " + std::to_string(all) + " level" + (all == 1 ? "" : "s"));
        if (level < h.missingFinest)
            throw RangeError("--level " + std::to_string(level) + ": " + data + " is truncated and holds only levels " +
                             std::to_string(h.missingFinest) + " to " + std::to_string(all - 1) + " (of 0 to " +
                             std::to_string(all - 1) + "); pass --level " + std::to_string(h.missingFinest) +
                             " for the finest there, or build it again");
        Volume v = *h.levels[level - h.missingFinest];
        // The stored surface is the data's; one chosen by --surface is the finest level's (the data's points).
        if (boundary && surface.kind != SurfaceChoice::Kind::Auto)
            *boundary = std::make_shared<const BoundarySurface>(boundaryWithWarning(*h.levels[0], surface, out));
        else if (boundary)
            *boundary = h.boundary ? h.boundary : std::make_shared<const BoundarySurface>(convexHullOfPoints(v));
        return v;
    }
    if (level != 0)
        throw UsageError("--level " + std::to_string(level) + ": " + data +
                         " is not a hierarchy; build one with slabcast-cli build");
    if (data.rfind("demo:", 0) == 0) {
        // "demo:halos", or a session's "demo:halos?points=200000&seed=1"; --points overrides the count.
        DemoOptions d;
        try {
            d = demoOptionsFromDescription(std::string_view(data).substr(5));
        } catch (const RangeError& e) {
            throw UsageError(e.what());
        }
        if (p.value("--points")) d.points = std::size_t(integerOption(p, "--points", 200000, 4, 100000000));
        Volume v = generateDemoScene(d);
        if (boundary) *boundary = std::make_shared<const BoundarySurface>(boundaryWithWarning(v, surface, out));
        return v;
    }
    ReadOptions options;
    if (auto q = p.value("--q")) options.plot3dSolution = *q;
    options.keepCells = keepCells || boundary;
    Volume v = readVolume(data, options);
    if (boundary) {
        *boundary = std::make_shared<const BoundarySurface>(boundaryWithWarning(v, surface, out));
        if (!keepCells) v.cells = {};
    }
    return v;
}

bool occupancyOption(const Parsed& p, const std::optional<Session>& session) {
    const auto value = p.value("--occupancy");
    if (!value) return session ? session->occupancy : true;
    if (*value != "on" && *value != "off")
        throw UsageError("unknown occupancy '" + *value + "': expected on or off");
    return *value == "on";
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
    if (p.has("--log") && p.has("--linear")) throw UsageError("--log and --linear exclude each other");
    if (auto path = p.value("--tf")) {
        ImportedTransferFunction in = readParaViewPreset(*path);
        for (const std::string& w : in.warnings)
            out << "warning: " << *path << ": " << w << "\n";
        tf = in.tf;
        if (p.has("--log") || p.has("--linear"))
            out << "warning: " << (p.has("--log") ? "--log" : "--linear") << " ignored: the scale is the preset's\n";
    } else {
        if (!std::isfinite(field.stats.min))
            throw RangeError("field '" + field.name + "' has no finite value to base a transfer function on");
        std::optional<ScalarScale> scale;
        if (p.has("--log")) scale = ScalarScale::Log;
        if (p.has("--linear")) scale = ScalarScale::Linear;
        try {
            tf = defaultTransferFunction(field, bounds, scale);
        } catch (const RangeError&) {
            throw RangeError("field '" + field.name + "' has no positive value for --log");
        }
    }
    out << "Scale:    " << scaleNote(tf, field, p.value("--tf") ? "the preset's" : p.has("--log") ? "--log" : p.has("--linear") ? "--linear" : "") << "\n";
    if (auto u = p.value("--unit-distance")) {
        const auto v = TextScanner::parseDouble(*u);
        if (!v) throw UsageError("option --unit-distance expects a number, got '" + *u + "'");
        tf.unitDistance = *v;
    }
    if (!(tf.unitDistance > 0.0)) tf.unitDistance = 1.0;
    tf.validate();
    return tf;
}

std::string scaleNote(const TransferFunction& tf, const Field& field, const std::string& source) {
    std::string note = describeScale(field.stats, tf.scale);
    if (!source.empty()) return note + ", " + source;
    if (tf.scale == ScalarScale::Log) return note + " by default; --linear for a linear scale";
    return note + " by default" + (field.stats.min >= 0.0 ? "; --log for a log scale" : "");
}

void warnIfConstant(const Volume& volume, std::size_t field, std::ostream& out) {
    const Field& f = volume.fields[field];
    if (!f.stats.isConstant()) return;
    std::string varying;
    for (const Field& x : volume.fields)
        if (!x.stats.isConstant()) varying += (varying.empty() ? "" : ", ") + x.name;
    std::ostringstream value;
    value << f.stats.min;
    out << "warning: field '" << f.name << "' "
        << (std::isfinite(f.stats.min) ? "is constant (" + value.str() + " everywhere)" : "has no finite value")
        << ": the picture shows nothing; "
        << (varying.empty() ? "no field of the data varies" : "fields that vary: " + varying + " (--field NAME)")
        << "\n";
}

std::pair<std::filesystem::path, std::string> imageOutput(const Parsed& p, const std::string& command) {
    const auto output = p.value("-o") ? p.value("-o") : p.value("--output");
    if (!output) throw UsageError(command + " needs -o OUT.exr or -o OUT.png");
    const std::filesystem::path path = *output;
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
    if (extension != ".exr" && extension != ".png")
        throw UsageError("output '" + *output + "' must end in .exr or .png");
    return {path, extension};
}

FrameArguments frameArguments(const Parsed& p, std::ostream& out) {
    FrameArguments a;
    if (std::filesystem::path(p.positional[0]).extension() == ".slabcast") {
        LoadedSession loaded = loadSession(p.positional[0]);
        for (const std::string& w : loaded.warnings)
            out << "warning: " << p.positional[0] << ": " << w << "\n";
        a.session = std::move(loaded.session);
    }
    const std::optional<Session>& s = a.session;
    a.data = s ? s->dataFile.string() : p.positional[0];
    a.level = std::size_t(integerOption(p, "--level", s && !s->level.automatic ? s->level.fixed : 0, 0, 64));
    std::tie(a.width, a.height) = s && !p.value("--size") ? std::pair<int, int>(s->width, s->height)
                                                          : parseSize(p.value("--size").value_or("1024x768"));
    return a;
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

void writePng(const std::filesystem::path& path, const ImageRgba& flat) {
    // The values as they are, no transfer curve: ParaView blends a transfer function's colours and the
    // background as display values and writes them so (issue 17: an sRGB encode made every colour paler and
    // the 0.1 background 89/255 where ParaView shows 25/255).
    QImage image(flat.width(), flat.height(), QImage::Format_RGB888);
    for (int row = 0; row < flat.height(); ++row) {
        uchar* line = image.scanLine(row);
        for (int col = 0; col < flat.width(); ++col) {
            const glm::vec4& p = flat.at(col, row);
            for (int c = 0; c < 3; ++c)
                line[3 * col + c] = uchar(std::lround(255.0f * std::clamp(p[c], 0.0f, 1.0f)));
        }
    }
    QSaveFile file(QString::fromStdString(path.string()));
    if (!file.open(QIODevice::WriteOnly) || !image.save(&file, "PNG") || !file.commit())
        throw IoError(path, "cannot write the PNG: " + file.errorString().toStdString());
}

std::string cameraText(const Camera& c) {
    return exrCameraText(c);
}

std::string ms(double seconds) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(seconds < 0.01 ? 2 : 1) << 1e3 * seconds << " ms";
    return s.str();
}


std::size_t fieldIndex(const Parsed& p, const Volume& volume, const std::string& dataName) {
    if (volume.fields.empty()) throw RangeError(dataName + " has no point field to render");
    std::size_t field = defaultFieldIndex(volume); // the first that varies
    if (auto name = p.value("--field")) {
        const Field* f = volume.findField(*name);
        if (!f) {
            std::string names;
            for (const Field& x : volume.fields)
                names += (names.empty() ? "" : ", ") + x.name;
            throw UsageError("no field '" + *name + "' in " + dataName + " (fields: " + names + ")");
        }
        field = std::size_t(f - volume.fields.data());
    }
    return field;
}

} // namespace slabcast::cli
