// SPDX-License-Identifier: BSD-3-Clause
#include "model/transfer_function_io.h"

#include "data/error.h"
#include "io/file_buffer.h"

#include <QByteArray>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonParseError>
#include <QString>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

namespace slabcast {
namespace {

std::string str(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

std::vector<double> numbers(const QJsonObject& o, const char* key, const std::string& source) {
    std::vector<double> out;
    const QJsonValue v = o.value(QLatin1String(key));
    if (v.isUndefined()) return out;
    if (!v.isArray()) throw IoError(source, std::string(key) + ": expected an array of numbers");
    const QJsonArray a = v.toArray();
    for (qsizetype i = 0; i < a.size(); ++i) {
        if (!a[i].isDouble())
            throw IoError(source, std::string(key) + "[" + std::to_string(i) + "]: expected a number");
        const double x = a[i].toDouble();
        if (!std::isfinite(x))
            throw IoError(source, std::string(key) + "[" + std::to_string(i) + "]: expected a finite number");
        out.push_back(x);
    }
    if (out.size() % 4 != 0)
        throw IoError(source, std::string(key) + " has " + std::to_string(out.size()) +
                                  " numbers; expected groups of 4 (x and three values)");
    return out;
}

} // namespace

ImportedTransferFunction parseParaViewPreset(std::string_view json, const std::string& source,
                                             const std::string& name) {
    QJsonParseError error;
    const QJsonDocument doc =
        QJsonDocument::fromJson(QByteArray(json.data(), qsizetype(json.size())), &error);
    if (doc.isNull())
        throw IoError(source, "at byte " + std::to_string(error.offset) + ": not JSON (" +
                                  error.errorString().toStdString() + ")");
    std::vector<QJsonObject> presets;
    if (doc.isArray()) {
        for (const QJsonValue& v : doc.array())
            if (v.isObject()) presets.push_back(v.toObject());
    } else if (doc.isObject()) {
        presets.push_back(doc.object());
    }
    const auto chosen = std::find_if(presets.begin(), presets.end(), [&](const QJsonObject& o) {
        return name.empty() ? o.contains(QLatin1String("RGBPoints"))
                            : o.value(QLatin1String("Name")).toString().toStdString() == name;
    });
    if (chosen == presets.end())
        throw IoError(source, name.empty() ? "expected a ParaView preset: an object with RGBPoints"
                                           : "no preset named '" + name + "'");
    const QJsonObject& o = *chosen;

    ImportedTransferFunction out;
    TransferFunction& tf = out.tf;
    tf.name = o.value(QLatin1String("Name")).toString().toStdString();
    const std::vector<double> rgb = numbers(o, "RGBPoints", source);
    const std::vector<double> points = numbers(o, "Points", source);
    if (rgb.empty()) throw IoError(source, "RGBPoints: expected at least one colour point");
    if (o.value(QLatin1String("UseLogScale")).toBool()) tf.scale = ScalarScale::Log;

    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < rgb.size(); i += 4) {
        lo = std::min(lo, rgb[i]);
        hi = std::max(hi, rgb[i]);
    }
    for (std::size_t i = 0; i < points.size(); i += 4) {
        lo = std::min(lo, points[i]);
        hi = std::max(hi, points[i]);
    }
    tf.rangeMin = lo;
    tf.rangeMax = hi;
    if (tf.scale == ScalarScale::Log && !(lo > 0.0))
        throw IoError(source, "UseLogScale with a point at " + str(lo) + "; expected positive positions");
    const auto normalize = [&](double x) { return tf.normalize(x); };

    for (std::size_t i = 0; i < rgb.size(); i += 4) {
        for (int c = 1; c <= 3; ++c)
            if (!(rgb[i + c] >= 0.0 && rgb[i + c] <= 1.0))
                throw IoError(source, "RGBPoints[" + std::to_string(i + c) + "] = " + str(rgb[i + c]) +
                                          ": expected a colour component in [0, 1]");
        if (i > 0 && rgb[i] < rgb[i - 4])
            throw IoError(source, "RGBPoints[" + std::to_string(i) + "]: positions must not decrease");
        tf.colors.push_back({normalize(rgb[i]), {rgb[i + 1], rgb[i + 2], rgb[i + 3]}});
    }
    bool shaped = false;
    for (std::size_t i = 0; i < points.size(); i += 4) {
        if (!(points[i + 1] >= 0.0 && points[i + 1] <= 1.0))
            throw IoError(source, "Points[" + std::to_string(i + 1) + "] = " + str(points[i + 1]) +
                                      ": expected an opacity in [0, 1]");
        if (i > 0 && points[i] < points[i - 4])
            throw IoError(source, "Points[" + std::to_string(i) + "]: positions must not decrease");
        shaped |= points[i + 2] != 0.5 || points[i + 3] != 0.0;
        tf.opacities.push_back({normalize(points[i]), points[i + 1]});
    }
    if (tf.opacities.empty()) tf.opacities = {{0.0, 0.0}, {1.0, 1.0}};
    if (shaped) out.warnings.push_back("opacity midpoints and sharpness are not kept: the opacity is piecewise linear");
    const std::string space = o.value(QLatin1String("ColorSpace")).toString().toStdString();
    if (!space.empty() && space != "RGB")
        out.warnings.push_back("colour space " + space + " is interpolated in RGB");
    for (const char* key : {"UseBelowRangeColor", "UseAboveRangeColor"})
        if (o.value(QLatin1String(key)).toBool())
            out.warnings.push_back(std::string(key) + " is not kept: values outside the range take the end colours");
    tf.validate();
    return out;
}

ImportedTransferFunction readParaViewPreset(const std::filesystem::path& path, const std::string& name) {
    const FileBuffer file = FileBuffer::read(path);
    return parseParaViewPreset(file.text(), path.string(), name);
}

std::string paraViewPresetJson(const TransferFunction& tf, const std::string& name) {
    tf.validate();
    const auto dataValue = [&](double t) {
        if (tf.scale == ScalarScale::Log)
            return std::exp(std::log(tf.rangeMin) + t * (std::log(tf.rangeMax) - std::log(tf.rangeMin)));
        return tf.rangeMin + t * (tf.rangeMax - tf.rangeMin);
    };
    QJsonArray rgb, points;
    for (const ColorPoint& c : tf.colors) {
        rgb.append(dataValue(c.t));
        rgb.append(c.rgb.x);
        rgb.append(c.rgb.y);
        rgb.append(c.rgb.z);
    }
    for (const OpacityPoint& p : tf.opacities) {
        points.append(dataValue(p.t));
        points.append(p.opacity);
        points.append(0.5);
        points.append(0.0);
    }
    QJsonObject o;
    o.insert("Name", QString::fromStdString(name));
    o.insert("ColorSpace", "RGB");
    o.insert("NanColor", QJsonArray{0.0, 0.0, 0.0});
    o.insert("Discretize", 0);
    o.insert("RGBPoints", rgb);
    o.insert("Points", points);
    o.insert("AutomaticRescaleRangeMode", "Never");
    if (tf.scale == ScalarScale::Log) o.insert("UseLogScale", true);
    o.insert("Creator", "Slabcast");
    return QJsonDocument(QJsonArray{o}).toJson(QJsonDocument::Indented).toStdString();
}

std::string transferFunctionHash(const TransferFunction& tf) {
    std::uint64_t h = 14695981039346656037ull;
    const auto add = [&](double v) {
        unsigned char bytes[sizeof v];
        std::memcpy(bytes, &v, sizeof v);
        for (unsigned char b : bytes) {
            h ^= b;
            h *= 1099511628211ull;
        }
    };
    for (const ColorPoint& c : tf.colors) {
        add(c.t);
        add(c.rgb.x);
        add(c.rgb.y);
        add(c.rgb.z);
    }
    add(-1.0);
    for (const OpacityPoint& p : tf.opacities) {
        add(p.t);
        add(p.opacity);
    }
    add(tf.rangeMin);
    add(tf.rangeMax);
    add(tf.scale == ScalarScale::Log ? 1.0 : 0.0);
    add(tf.unitDistance);
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return text;
}

} // namespace slabcast
