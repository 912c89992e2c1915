// SPDX-License-Identifier: BSD-3-Clause
#include "model/visit_color_table.h"

#include "data/error.h"
#include "io/file_buffer.h"

#include <QString>
#include <QStringList>
#include <QXmlStreamReader>

#include <algorithm>
#include <cmath>
#include <optional>

namespace slabcast {

namespace {

struct PendingPoint {
    std::optional<glm::dvec3> rgb;
    std::optional<double> position;
    int alpha = 255;
    std::uint64_t line = 0;
};

} // namespace

VisItColorTable parseVisItColorTable(std::string_view xml, const std::string& source) {
    QXmlStreamReader reader(QByteArray(xml.data(), qsizetype(xml.size())));
    VisItColorTable table;
    std::vector<QString> objects; // the names of the open <Object> elements
    PendingPoint point;
    bool inPoint = false;
    bool discrete = false;
    bool sawTable = false;
    const auto fail = [&](const std::string& message) -> IoError {
        return IoError::atLine(source, std::uint64_t(reader.lineNumber()), message);
    };
    while (!reader.atEnd()) {
        reader.readNext();
        if (reader.isStartElement()) {
            const QString element = reader.name().toString();
            const QString name = reader.attributes().value("name").toString();
            if (element == "Object") {
                objects.push_back(name);
                if (name == "ColorTable" || name == "ColorControlPointList") sawTable = true;
                if (name == "ColorControlPoint") {
                    if (inPoint) throw fail("ColorControlPoint inside another ColorControlPoint");
                    point = PendingPoint{};
                    point.line = std::uint64_t(reader.lineNumber());
                    inPoint = true;
                }
            } else if (element == "Field") {
                const std::uint64_t line = std::uint64_t(reader.lineNumber());
                const QString text = reader.readElementText(QXmlStreamReader::SkipChildElements).trimmed();
                if (reader.hasError()) break;
                if (inPoint && name == "colors") {
                    const QStringList parts = text.split(' ', Qt::SkipEmptyParts);
                    if (parts.size() != 3 && parts.size() != 4)
                        throw IoError::atLine(source, line, "colors: expected 3 or 4 integers in [0, 255], got '" +
                                                                text.toStdString() + "'");
                    int c[4] = {0, 0, 0, 255};
                    for (qsizetype i = 0; i < parts.size(); ++i) {
                        bool ok = false;
                        c[i] = parts[i].toInt(&ok);
                        if (!ok || c[i] < 0 || c[i] > 255)
                            throw IoError::atLine(source, line, "colors: '" + parts[i].toStdString() +
                                                                    "' is not an integer in [0, 255]");
                    }
                    point.rgb = glm::dvec3(c[0], c[1], c[2]) / 255.0;
                    point.alpha = c[3];
                } else if (inPoint && name == "position") {
                    bool ok = false;
                    const double t = text.toDouble(&ok);
                    if (!ok || !std::isfinite(t) || t < 0.0 || t > 1.0)
                        throw IoError::atLine(source, line, "position: '" + text.toStdString() +
                                                                "' is not a number in [0, 1]");
                    point.position = t;
                } else if (name == "discreteFlag") {
                    discrete = text == "true";
                }
            }
        } else if (reader.isEndElement() && reader.name() == QLatin1String("Object")) {
            if (!objects.empty() && objects.back() == "ColorControlPoint" && inPoint) {
                if (!point.rgb) throw IoError::atLine(source, point.line, "ColorControlPoint without colors");
                if (!point.position) throw IoError::atLine(source, point.line, "ColorControlPoint without position");
                if (point.alpha != 255 && table.warnings.empty())
                    table.warnings.push_back("alpha of the colour points ignored (opacity is a separate curve)");
                table.colors.push_back({*point.position, *point.rgb});
                inPoint = false;
            }
            if (!objects.empty()) objects.pop_back();
        }
    }
    if (reader.hasError()) throw fail("malformed XML: " + reader.errorString().toStdString());
    if (!sawTable) throw IoError(source, "not a VisIt colour table: no ColorTable or ColorControlPointList object");
    if (table.colors.empty()) throw IoError(source, "the colour table has no ColorControlPoint");
    if (!std::is_sorted(table.colors.begin(), table.colors.end(),
                        [](const ColorPoint& a, const ColorPoint& b) { return a.t < b.t; })) {
        std::stable_sort(table.colors.begin(), table.colors.end(),
                         [](const ColorPoint& a, const ColorPoint& b) { return a.t < b.t; });
        table.warnings.push_back("control points sorted by position");
    }
    if (discrete) table.warnings.push_back("discrete colour table interpolated linearly");
    return table;
}

VisItColorTable readVisItColorTable(const std::filesystem::path& path) {
    const FileBuffer file = FileBuffer::read(path);
    return parseVisItColorTable(file.text(), path.string());
}

} // namespace slabcast
