// SPDX-License-Identifier: BSD-3-Clause
#include "model/session.h"

#include "data/error.h"
#include "io/atomic_file.h"
#include "io/file_buffer.h"

#include <QByteArray>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonParseError>
#include <QString>

#include <cmath>
#include <set>

namespace slabcast {
namespace {

QJsonArray vec3(const glm::dvec3& v) {
    return QJsonArray{v.x, v.y, v.z};
}

// Reads one JSON object, naming the member path in errors and remembering which keys were used, so that
// the others can be reported as unknown.
class ObjectReader {
  public:
    ObjectReader(const QJsonObject& o, std::string path, const std::filesystem::path& file)
        : m_o(o), m_path(std::move(path)), m_file(file) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw IoError(m_file, name(key) + ": " + what);
    }
    std::string name(const std::string& key) const { return m_path.empty() ? key : m_path + "." + key; }
    bool has(const char* key) {
        m_used.insert(key);
        return m_o.contains(QLatin1String(key)) && !m_o.value(QLatin1String(key)).isNull();
    }
    QJsonValue value(const char* key, bool required) {
        m_used.insert(key);
        const QJsonValue v = m_o.value(QLatin1String(key));
        if (v.isUndefined() && required) fail(key, "missing");
        return v;
    }
    double number(const char* key, std::optional<double> fallback = std::nullopt) {
        const QJsonValue v = value(key, !fallback);
        if (v.isUndefined()) return *fallback;
        if (!v.isDouble() || !std::isfinite(v.toDouble())) fail(key, "expected a finite number");
        return v.toDouble();
    }
    std::string string(const char* key, std::optional<std::string> fallback = std::nullopt) {
        const QJsonValue v = value(key, !fallback);
        if (v.isUndefined()) return *fallback;
        if (!v.isString()) fail(key, "expected a string");
        return v.toString().toStdString();
    }
    bool boolean(const char* key, bool fallback) {
        const QJsonValue v = value(key, false);
        if (v.isUndefined()) return fallback;
        if (!v.isBool()) fail(key, "expected true or false");
        return v.toBool();
    }
    std::vector<double> numbers(const char* key, std::size_t count) {
        const QJsonValue v = value(key, true);
        if (!v.isArray() || std::size_t(v.toArray().size()) != count)
            fail(key, "expected " + std::to_string(count) + " numbers");
        std::vector<double> out;
        for (const QJsonValue& x : v.toArray()) {
            if (!x.isDouble() || !std::isfinite(x.toDouble())) fail(key, "expected finite numbers");
            out.push_back(x.toDouble());
        }
        return out;
    }
    glm::dvec3 vector3(const char* key) {
        const std::vector<double> v = numbers(key, 3);
        return {v[0], v[1], v[2]};
    }
    ObjectReader object(const char* key) {
        const QJsonValue v = value(key, true);
        if (!v.isObject()) fail(key, "expected an object");
        return ObjectReader(v.toObject(), name(key), m_file);
    }
    QJsonArray array(const char* key) {
        const QJsonValue v = value(key, true);
        if (!v.isArray()) fail(key, "expected an array");
        return v.toArray();
    }
    void unknownKeys(std::vector<std::string>& warnings) const {
        for (const QString& k : m_o.keys())
            if (!m_used.count(k.toStdString()))
                warnings.push_back("unknown key '" + name(k.toStdString()) + "', skipping it");
    }

  private:
    QJsonObject m_o;
    std::string m_path;
    const std::filesystem::path& m_file;
    std::set<std::string> m_used;
};

// "demo:halos" and the like name a built-in demo scene (slabcast-cli render), not a file.
bool isDemoScene(const std::filesystem::path& data) { return data.generic_string().rfind("demo:", 0) == 0; }

std::string relativeOrAbsolute(const std::filesystem::path& data, const std::filesystem::path& sessionPath) {
    if (data.empty() || isDemoScene(data)) return data.generic_string();
    std::error_code ec;
    const std::filesystem::path folder = std::filesystem::absolute(sessionPath, ec).parent_path();
    const std::filesystem::path absolute = std::filesystem::absolute(data, ec);
    const std::filesystem::path relative = absolute.lexically_relative(folder);
    // Beside or below the session (no "..", not on another root): store it relative, so the pair can move.
    if (!relative.empty() && *relative.begin() != ".." && relative.is_relative()) return relative.generic_string();
    return absolute.generic_string();
}

} // namespace

std::string boundaryModeName(BoundaryMode mode) {
    switch (mode) {
    case BoundaryMode::Nearest:
        return "nearest";
    case BoundaryMode::Transparent:
        return "transparent";
    case BoundaryMode::Hull:
        return "hull";
    }
    return "hull";
}

BoundaryMode boundaryModeFromName(const std::string& name) {
    if (name == "hull") return BoundaryMode::Hull;
    if (name == "nearest") return BoundaryMode::Nearest;
    if (name == "transparent") return BoundaryMode::Transparent;
    throw RangeError("boundary mode '" + name + "' is not one of hull, nearest, transparent");
}

std::string classificationName(Classification c) {
    return c == Classification::PerVertex ? "vertex" : "fragment";
}

Classification classificationFromName(const std::string& name) {
    if (name == "fragment") return Classification::PerFragment;
    if (name == "vertex") return Classification::PerVertex;
    throw RangeError("classification '" + name + "' is not one of fragment, vertex");
}

void Session::validate() const {
    camera.validate();
    transferFunction.validate();
    slicing.validate();
    if (level.fixed < 0 || level.fixed > 63) throw RangeError("level " + std::to_string(level.fixed) + " outside [0, 63]");
    if (level.cap < 0 || level.cap > 63) throw RangeError("level cap " + std::to_string(level.cap) + " outside [0, 63]");
    if (!(level.budgetMs > 0.0 && level.budgetMs <= 10000.0))
        throw RangeError("frame-time budget " + std::to_string(level.budgetMs) + " ms outside (0, 10000]");
    if (width < 1 || width > 65536 || height < 1 || height > 65536)
        throw RangeError("image size " + std::to_string(width) + "x" + std::to_string(height) +
                         " outside [1, 65536] per side");
    if (clipBox && clipBox->isEmpty()) throw RangeError("clip box is inverted");
    surface.validate();
    for (int c = 0; c < 3; ++c)
        if (!(background[c] >= 0.0 && background[c] <= 1.0))
            throw RangeError("background component " + std::to_string(background[c]) + " outside [0, 1]");
}

std::string sessionJson(const Session& s, const std::filesystem::path& sessionPath) {
    s.validate();
    QJsonObject data{{"file", QString::fromStdString(relativeOrAbsolute(s.dataFile, sessionPath))},
                     {"field", QString::fromStdString(s.field)}};
    QJsonObject level{{"mode", s.level.automatic ? "auto" : "fixed"},
                      {"fixed", s.level.fixed},
                      {"budgetMs", s.level.budgetMs},
                      {"cap", s.level.cap}};
    const Camera& c = s.camera;
    QJsonObject camera{{"eye", vec3(c.eye)},
                       {"centre", vec3(c.centre)},
                       {"up", vec3(c.up)},
                       {"viewAngle", c.viewAngle},
                       {"projection", c.projection == Projection::Perspective ? "perspective" : "orthographic"},
                       {"parallelScale", c.parallelScale}};
    const TransferFunction& t = s.transferFunction;
    QJsonArray colors, opacities;
    for (const ColorPoint& p : t.colors)
        colors.append(QJsonArray{p.t, p.rgb.x, p.rgb.y, p.rgb.z});
    for (const OpacityPoint& p : t.opacities)
        opacities.append(QJsonArray{p.t, p.opacity});
    QJsonObject tf{{"name", QString::fromStdString(t.name)},
                   {"range", QJsonArray{t.rangeMin, t.rangeMax}},
                   {"scale", t.scale == ScalarScale::Log ? "log" : "linear"},
                   {"unitDistance", t.unitDistance},
                   {"colors", colors},
                   {"opacities", opacities}};
    QJsonObject slicing{{"maxPointsPerSlab", double(s.slicing.maxPointsPerSlab)}, {"maxDepth", s.slicing.maxDepth}};
    slicing.insert("targetSlabCount", s.slicing.targetSlabCount ? QJsonValue(*s.slicing.targetSlabCount) : QJsonValue());
    QJsonObject render{{"slicing", slicing},
                       {"boundary", QString::fromStdString(boundaryModeName(s.boundary))},
                       {"classification", QString::fromStdString(classificationName(s.classification))},
                       {"occupancy", s.occupancy},
                       {"background", vec3(s.background)},
                       {"size", QJsonArray{s.width, s.height}}};
    render.insert("surface", QString::fromLatin1(surfaceKindName(s.surface.kind)));
    if (s.surface.alpha) render.insert("surfaceAlpha", *s.surface.alpha);
    QJsonObject root{{"format", "slabcast-session"}, {"version", kSessionFormatVersion}, {"data", data},
                     {"level", level},           {"camera", camera},                   {"transferFunction", tf},
                     {"render", render}};
    root.insert("clipBox", s.clipBox ? QJsonValue(QJsonObject{{"min", vec3(s.clipBox->min)}, {"max", vec3(s.clipBox->max)}})
                                     : QJsonValue());
    return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

LoadedSession parseSession(std::string_view json, const std::filesystem::path& sessionPath) {
    QJsonParseError error;
    const QJsonDocument doc = QJsonDocument::fromJson(QByteArray(json.data(), qsizetype(json.size())), &error);
    if (doc.isNull())
        throw IoError::atByte(sessionPath, std::uint64_t(error.offset),
                              "not a session: invalid JSON (" + error.errorString().toStdString() + ")");
    if (!doc.isObject()) throw IoError(sessionPath, "not a session: expected a JSON object");
    LoadedSession out;
    Session& s = out.session;
    ObjectReader root(doc.object(), "", sessionPath);
    if (root.string("format", std::string()) != "slabcast-session")
        root.fail("format", "expected \"slabcast-session\"");
    const double version = root.number("version");
    if (version > kSessionFormatVersion)
        root.fail("version", "session format " + std::to_string(int(version)) + " is newer than this Slabcast (" +
                                 std::to_string(kSessionFormatVersion) + "); update Slabcast to open it");
    if (version < 1) root.fail("version", "expected 1");

    ObjectReader data = root.object("data");
    const std::filesystem::path file = data.string("file");
    s.dataFile = file.is_absolute() || file.empty() || isDemoScene(file)
                     ? file
                     : (std::filesystem::absolute(sessionPath).parent_path() / file).lexically_normal();
    s.field = data.string("field", std::string());
    data.unknownKeys(out.warnings);

    if (root.has("level")) {
        ObjectReader level = root.object("level");
        const std::string mode = level.string("mode", std::string("auto"));
        if (mode != "auto" && mode != "fixed") level.fail("mode", "expected \"auto\" or \"fixed\"");
        s.level.automatic = mode == "auto";
        s.level.fixed = int(level.number("fixed", 0.0));
        s.level.budgetMs = level.number("budgetMs", 33.0);
        s.level.cap = int(level.number("cap", 0.0));
        level.unknownKeys(out.warnings);
    }

    ObjectReader camera = root.object("camera");
    s.camera.eye = camera.vector3("eye");
    s.camera.centre = camera.vector3("centre");
    s.camera.up = camera.vector3("up");
    s.camera.viewAngle = camera.number("viewAngle", 30.0);
    const std::string projection = camera.string("projection", std::string("perspective"));
    if (projection != "perspective" && projection != "orthographic")
        camera.fail("projection", "expected \"perspective\" or \"orthographic\"");
    s.camera.projection = projection == "perspective" ? Projection::Perspective : Projection::Orthographic;
    s.camera.parallelScale = camera.number("parallelScale", 1.0);
    camera.unknownKeys(out.warnings);

    ObjectReader tf = root.object("transferFunction");
    TransferFunction& t = s.transferFunction;
    t.name = tf.string("name", std::string());
    const std::vector<double> range = tf.numbers("range", 2);
    t.rangeMin = range[0];
    t.rangeMax = range[1];
    const std::string scale = tf.string("scale", std::string("linear"));
    if (scale != "linear" && scale != "log") tf.fail("scale", "expected \"linear\" or \"log\"");
    t.scale = scale == "log" ? ScalarScale::Log : ScalarScale::Linear;
    t.unitDistance = tf.number("unitDistance", 1.0);
    const auto points = [&](const char* key, std::size_t n) {
        std::vector<std::vector<double>> out;
        const QJsonArray a = tf.array(key);
        for (qsizetype i = 0; i < a.size(); ++i) {
            const QJsonArray p = a[i].toArray();
            if (!a[i].isArray() || std::size_t(p.size()) != n)
                tf.fail(key, "point " + std::to_string(i) + ": expected " + std::to_string(n) + " numbers");
            std::vector<double> v;
            for (const QJsonValue& x : p) {
                if (!x.isDouble()) tf.fail(key, "point " + std::to_string(i) + ": expected numbers");
                v.push_back(x.toDouble());
            }
            out.push_back(v);
        }
        return out;
    };
    for (const auto& p : points("colors", 4))
        t.colors.push_back({p[0], {p[1], p[2], p[3]}});
    for (const auto& p : points("opacities", 2))
        t.opacities.push_back({p[0], p[1]});
    tf.unknownKeys(out.warnings);

    if (root.has("clipBox")) {
        ObjectReader clip = root.object("clipBox");
        s.clipBox = Bounds{clip.vector3("min"), clip.vector3("max")};
        clip.unknownKeys(out.warnings);
    } else {
        root.value("clipBox", false);
    }

    if (root.has("render")) {
        ObjectReader render = root.object("render");
        if (render.has("slicing")) {
            ObjectReader sl = render.object("slicing");
            s.slicing.maxPointsPerSlab = std::size_t(sl.number("maxPointsPerSlab", 10000.0));
            s.slicing.maxDepth = int(sl.number("maxDepth", 20.0));
            if (sl.has("targetSlabCount"))
                s.slicing.targetSlabCount = int(sl.number("targetSlabCount"));
            else
                s.slicing.targetSlabCount.reset();
            sl.unknownKeys(out.warnings);
        }
        try {
            s.boundary = boundaryModeFromName(render.string("boundary", boundaryModeName(Session{}.boundary)));
            s.classification = classificationFromName(render.string("classification", std::string("fragment")));
        } catch (const RangeError& e) {
            throw IoError(sessionPath, std::string("render: ") + e.what());
        }
        s.occupancy = render.boolean("occupancy", true);
        const std::string surface = render.string("surface", std::string(surfaceKindName(SurfaceChoice::Kind::Auto)));
        const auto kind = surfaceKindFromName(surface);
        if (!kind) render.fail("surface", "expected \"auto\", \"convex\" or \"concave\", got \"" + surface + "\"");
        s.surface.kind = *kind;
        if (render.has("surfaceAlpha")) {
            const double alpha = render.number("surfaceAlpha");
            if (*kind != SurfaceChoice::Kind::Concave)
                render.fail("surfaceAlpha", "only with \"surface\": \"concave\", not \"" + surface + "\"");
            if (!(alpha > 0.0))
                render.fail("surfaceAlpha", "expected a positive number (a squared radius in data units), got " +
                                                QString::number(alpha).toStdString());
            s.surface.alpha = alpha;
        }
        if (render.has("background")) s.background = render.vector3("background");
        if (render.has("size")) {
            const std::vector<double> size = render.numbers("size", 2);
            s.width = int(size[0]);
            s.height = int(size[1]);
        }
        render.unknownKeys(out.warnings);
    }
    root.unknownKeys(out.warnings);
    try {
        s.validate();
    } catch (const RangeError& e) {
        throw IoError(sessionPath, e.what());
    }
    return out;
}

void saveSession(const std::filesystem::path& path, const Session& session) {
    writeFileAtomically(path, sessionJson(session, path));
}

LoadedSession loadSession(const std::filesystem::path& path) {
    const FileBuffer file = FileBuffer::read(path);
    return parseSession(file.text(), path);
}

Session defaultSession(const Volume& volume, std::size_t field) {
    if (field >= volume.fields.size())
        throw RangeError("field index " + std::to_string(field) + " outside [0, " + std::to_string(volume.fields.size()) + ")");
    Session s;
    s.dataFile = volume.sourcePath;
    s.field = volume.fields[field].name;
    s.camera = Camera::isometric(volume.bounds(), Projection::Perspective);
    s.transferFunction = defaultTransferFunction(volume.fields[field], volume.bounds());
    s.slicing = defaultSlicing();
    return s;
}

Session defaultSession(const Volume& volume) {
    if (volume.fields.empty()) throw RangeError("field index 0 outside [0, 0)");
    return defaultSession(volume, defaultFieldIndex(volume));
}

} // namespace slabcast
