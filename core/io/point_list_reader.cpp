// SPDX-License-Identifier: BSD-3-Clause
// Point lists: CSV or whitespace-separated text, one point per line, a header line naming the columns.
//
// Lines starting with # or % are comments (before the header and between data rows), blank lines are
// skipped. The separator is detected from the header: the most frequent of comma, semicolon and tab outside
// quotes, else runs of spaces and tabs. Fields may be quoted ("..." with "" for a quote). Coordinate
// columns: x, y, z or Points:0, Points:1, Points:2 (ParaView), case-insensitive, optionally followed by a
// unit in brackets ("x [m]", "X(km)"). Every other column becomes a field; ParaView's component columns
// NAME:0, NAME:1, ... become one vector array (NAME_Magnitude, NAME_X, ...). Empty values and "nan" are
// NaN (counted by Volume::finalize); with semicolons, decimal commas ("1,5") are accepted.
#include "io/volume_reader.h"

#include "data/memory_budget.h"

#include "io/text_scanner.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace slabcast {

namespace {

enum class Separator { Comma, Semicolon, Tab, Whitespace };

char separatorChar(Separator s) {
    switch (s) {
    case Separator::Comma: return ',';
    case Separator::Semicolon: return ';';
    case Separator::Tab: return '\t';
    case Separator::Whitespace: return ' ';
    }
    return ',';
}

std::string_view separatorName(Separator s) {
    switch (s) {
    case Separator::Comma: return "comma-separated";
    case Separator::Semicolon: return "semicolon-separated";
    case Separator::Tab: return "tab-separated";
    case Separator::Whitespace: return "whitespace-separated";
    }
    return "";
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return out;
}

/// Lines of the text with their numbers; '\r' before '\n' is dropped.
class LineReader {
public:
    explicit LineReader(std::string_view text) : m_text(text) {}
    bool next(std::string_view& line) {
        if (m_pos >= m_text.size()) return false;
        const std::size_t nl = m_text.find('\n', m_pos);
        const std::size_t end = nl == std::string_view::npos ? m_text.size() : nl;
        line = m_text.substr(m_pos, end - m_pos);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        m_pos = end + 1;
        ++m_line;
        return true;
    }
    std::uint64_t line() const { return m_line; }
    std::size_t remainingBytes() const { return m_pos >= m_text.size() ? 0 : m_text.size() - m_pos; }

private:
    std::string_view m_text;
    std::size_t m_pos = 0;
    std::uint64_t m_line = 0;
};

bool isCommentOrBlank(std::string_view line) {
    const std::string_view t = trim(line);
    return t.empty() || t.front() == '#' || t.front() == '%';
}

/// Splits a line into fields. Quoted fields ("...") keep their inner text (with "" left as is; only names
/// need unescaping). Returns false, with `error` set, for an unterminated quote.
bool splitFields(std::string_view line, Separator sep, std::vector<std::string_view>& out, std::string& error) {
    out.clear();
    const char sc = separatorChar(sep);
    const bool ws = sep == Separator::Whitespace;
    std::size_t pos = 0;
    const std::size_t n = line.size();
    auto isSep = [&](char c) { return ws ? (c == ' ' || c == '\t') : c == sc; };
    if (ws) {
        while (pos < n && isSep(line[pos])) ++pos;
        if (pos == n) return true;
    }
    for (;;) {
        // Leading blanks of a field (not for tabs, which are the separator).
        while (pos < n && (line[pos] == ' ' || (line[pos] == '\t' && sep != Separator::Tab))) ++pos;
        std::string_view field;
        if (pos < n && line[pos] == '"') {
            const std::size_t start = ++pos;
            for (;;) {
                if (pos >= n) {
                    error = "unterminated quote in column " + std::to_string(out.size() + 1);
                    return false;
                }
                if (line[pos] == '"') {
                    if (pos + 1 < n && line[pos + 1] == '"') {
                        pos += 2;
                        continue;
                    }
                    break;
                }
                ++pos;
            }
            field = line.substr(start, pos - start);
            ++pos; // closing quote
            while (pos < n && !isSep(line[pos])) {
                if (line[pos] != ' ' && line[pos] != '\t') {
                    error = "unexpected text after the closing quote in column " + std::to_string(out.size() + 1);
                    return false;
                }
                ++pos;
            }
        } else {
            const std::size_t start = pos;
            while (pos < n && !isSep(line[pos])) ++pos;
            field = trim(line.substr(start, pos - start));
        }
        out.push_back(field);
        if (pos >= n) return true;
        // At a separator.
        if (ws) {
            while (pos < n && isSep(line[pos])) ++pos;
            if (pos >= n) return true;
        } else {
            ++pos;
            if (pos >= n) {
                out.push_back({}); // a separator at the end: one more, empty, field
                return true;
            }
        }
    }
}

Separator detectSeparator(std::string_view header) {
    std::size_t comma = 0, semicolon = 0, tab = 0;
    bool inQuotes = false;
    for (char c : header) {
        if (c == '"') inQuotes = !inQuotes;
        if (inQuotes) continue;
        comma += c == ',';
        semicolon += c == ';';
        tab += c == '\t';
    }
    if (comma == 0 && semicolon == 0 && tab == 0) return Separator::Whitespace;
    if (comma >= semicolon && comma >= tab) return Separator::Comma;
    if (semicolon >= tab) return Separator::Semicolon;
    return Separator::Tab;
}

std::string unescapeQuotes(std::string_view s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        out.push_back(s[i]);
        if (s[i] == '"' && i + 1 < s.size() && s[i + 1] == '"') ++i;
    }
    return out;
}

/// 0, 1, 2 for an x, y, z column name; -1 otherwise.
int coordinateAxis(std::string_view name) {
    std::string n = lower(trim(name));
    // A unit after the name: "x [m]", "x(km)".
    if (const auto b = n.find_first_of("[("); b != std::string::npos && b > 0) n = std::string(trim(n.substr(0, b)));
    if (n == "x" || n == "points:0" || n == "points_0" || n == "coordinates:0") return 0;
    if (n == "y" || n == "points:1" || n == "points_1" || n == "coordinates:1") return 1;
    if (n == "z" || n == "points:2" || n == "points_2" || n == "coordinates:2") return 2;
    return -1;
}

/// "Velocity:2" -> ("Velocity", 2); nullopt for other names.
std::optional<std::pair<std::string, int>> componentName(const std::string& name) {
    const auto colon = name.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 >= name.size()) return std::nullopt;
    const auto index = TextScanner::parseInt(std::string_view(name).substr(colon + 1));
    if (!index || *index < 0 || *index > 64) return std::nullopt;
    return std::make_pair(name.substr(0, colon), int(*index));
}

struct Column {
    std::string name;
    int axis = -1; // 0..2 for coordinates
    std::vector<double> values;
};

} // namespace

/// Reads a CSV or whitespace-separated point list (see the top of this file). Throws IoError naming the file
/// and the line: no header, no x/y/z column, a row with another number of columns, a value that is not a
/// number, a NaN or empty coordinate, an unterminated quote, a binary file.
Volume readPointList(const FileBuffer& file, const ReadOptions& options) {
    const std::filesystem::path& path = file.path();
    std::string_view text = file.text();
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    if (text.find('\0') != std::string_view::npos)
        throw IoError::atByte(path, text.find('\0'), "a NUL byte: this is a binary file, not a text point list");

    LineReader lines(text);
    std::string_view line;
    bool haveHeader = false;
    while (lines.next(line))
        if (!isCommentOrBlank(line)) {
            haveHeader = true;
            break;
        }
    if (!haveHeader)
        throw IoError::atLine(path, lines.line(),
                              "expected a header line naming the columns (x, y, z and values), found the end of the file");
    const std::uint64_t headerLine = lines.line();
    const Separator sep = detectSeparator(line);

    std::vector<std::string_view> fields;
    std::string error;
    if (!splitFields(line, sep, fields, error)) throw IoError::atLine(path, headerLine, error);
    // Trailing empty names come from separators at the end of every line (some spreadsheets): ignored.
    while (!fields.empty() && fields.back().empty()) fields.pop_back();

    std::vector<Column> columns(fields.size());
    int axisColumn[3] = {-1, -1, -1};
    for (std::size_t c = 0; c < fields.size(); ++c) {
        Column& col = columns[c];
        col.name = unescapeQuotes(fields[c]);
        if (col.name.empty()) col.name = "column_" + std::to_string(c + 1);
        col.axis = coordinateAxis(col.name);
        if (col.axis >= 0) {
            if (axisColumn[col.axis] >= 0)
                throw IoError::atLine(path, headerLine,
                                      "columns " + std::to_string(axisColumn[col.axis] + 1) + " and " +
                                          std::to_string(c + 1) + " both name the " + "xyz"[col.axis] +
                                          " coordinate ('" + columns[std::size_t(axisColumn[col.axis])].name +
                                          "', '" + col.name + "')");
            axisColumn[col.axis] = int(c);
        }
    }
    for (int axis = 0; axis < 3; ++axis)
        if (axisColumn[axis] < 0) {
            std::string names;
            for (std::size_t c = 0; c < columns.size() && c < 12; ++c)
                names += (c ? ", " : "") + quotedToken(columns[c].name);
            if (columns.size() > 12) names += ", ...";
            throw IoError::atLine(path, headerLine,
                                  std::string("the header names no ") + "xyz"[axis] +
                                      " column; expected columns x, y, z (or Points:0, Points:1, Points:2) and "
                                      "value columns, found " +
                                      std::to_string(columns.size()) + " (" + names + ")");
        }

    // Rows: at most one per remaining line; reserve from that bound (from the file, not from a claim).
    // A row needs at least one byte per column (a value or a separator, and the newline).
    const std::string_view rest = text.substr(text.size() - lines.remainingBytes());
    const std::size_t maxRows = std::min<std::size_t>(std::size_t(std::count(rest.begin(), rest.end(), '\n')) + 1,
                                                      rest.size() / std::max<std::size_t>(1, columns.size()) + 1);
    // The rows are real (one a line), but a large text file still needs more memory as numbers than as text.
    if (auto shortfall = pointMemoryShortfall(maxRows, std::int64_t(columns.size()) - 3))
        throw IoError::atLine(path, headerLine, "up to " + std::to_string(maxRows) + " rows: " + *shortfall);
    for (Column& col : columns) col.values.reserve(maxRows);

    const std::size_t expected = columns.size();
    const bool decimalComma = sep == Separator::Semicolon;
    std::string scratch;
    while (lines.next(line)) {
        if (isCommentOrBlank(line)) continue;
        if (!splitFields(line, sep, fields, error)) throw IoError::atLine(path, lines.line(), error);
        // Extra fields are tolerated only when empty (a separator at the end of the line).
        std::size_t count = fields.size();
        while (count > expected && fields[count - 1].empty()) --count;
        if (count != expected)
            throw IoError::atLine(path, lines.line(),
                                  "expected " + std::to_string(expected) + " columns (as named by the header on line " +
                                      std::to_string(headerLine) + "), found " + std::to_string(count));
        for (std::size_t c = 0; c < expected; ++c) {
            const std::string_view token = trim(fields[c]);
            double value = std::numeric_limits<double>::quiet_NaN();
            if (!token.empty()) {
                std::optional<double> parsed = TextScanner::parseDouble(token);
                if (!parsed && decimalComma && token.find(',') != std::string_view::npos &&
                    token.find('.') == std::string_view::npos) {
                    scratch.assign(token);
                    std::replace(scratch.begin(), scratch.end(), ',', '.');
                    parsed = TextScanner::parseDouble(scratch);
                }
                if (!parsed)
                    throw IoError::atLine(path, lines.line(),
                                          "column '" + columns[c].name + "': expected a number, found " +
                                              quotedToken(token));
                value = *parsed;
            }
            if (columns[c].axis >= 0 && !std::isfinite(value))
                throw IoError::atLine(path, lines.line(),
                                      std::string("the ") + "xyz"[columns[c].axis] + " coordinate (column '" +
                                          columns[c].name + "') is " +
                                          (token.empty() ? std::string("empty") : quotedToken(token)) +
                                          "; every point needs finite x, y, z");
            columns[c].values.push_back(value);
        }
    }

    Volume volume;
    volume.sourcePath = path.string();
    volume.format = "point list (" + std::string(separatorName(sep)) + ", " + std::to_string(columns.size()) +
                    " columns)";
    const std::vector<double>& xs = columns[std::size_t(axisColumn[0])].values;
    const std::vector<double>& ys = columns[std::size_t(axisColumn[1])].values;
    const std::vector<double>& zs = columns[std::size_t(axisColumn[2])].values;
    volume.setPositions(xs.size(), [&](std::size_t i) { return glm::dvec3(xs[i], ys[i], zs[i]); });

    // Value columns, in file order; NAME:0 .. NAME:k-1 (k >= 2, all present) become one array.
    std::map<std::string, std::vector<int>> components; // name -> column per component
    for (std::size_t c = 0; c < columns.size(); ++c) {
        if (columns[c].axis >= 0) continue;
        if (auto comp = componentName(columns[c].name)) {
            auto& slots = components[comp->first];
            if (slots.size() <= std::size_t(comp->second)) slots.resize(std::size_t(comp->second) + 1, -1);
            if (slots[std::size_t(comp->second)] < 0) slots[std::size_t(comp->second)] = int(c);
        }
    }
    auto isArray = [&](const std::string& name) {
        auto it = components.find(name);
        return it != components.end() && it->second.size() >= 2 &&
               std::none_of(it->second.begin(), it->second.end(), [](int c) { return c < 0; });
    };
    std::vector<std::string> used;
    auto uniqueName = [&](std::string name) {
        std::string candidate = name;
        for (int k = 2; std::find(used.begin(), used.end(), candidate) != used.end(); ++k)
            candidate = name + "_" + std::to_string(k);
        if (candidate != name) volume.warnings.push_back("column '" + name + "' appears twice; the second is '" + candidate + "'");
        used.push_back(candidate);
        return candidate;
    };
    const std::size_t n = xs.size();
    for (std::size_t c = 0; c < columns.size(); ++c) {
        if (columns[c].axis >= 0) continue;
        const auto comp = componentName(columns[c].name);
        if (comp && isArray(comp->first)) {
            const auto& slots = components[comp->first];
            if (slots[0] != int(c)) continue; // added with its first component
            const int k = int(slots.size());
            std::vector<double> interleaved(n * std::size_t(k));
            for (int j = 0; j < k; ++j) {
                const auto& v = columns[std::size_t(slots[std::size_t(j)])].values;
                for (std::size_t i = 0; i < n; ++i) interleaved[i * std::size_t(k) + std::size_t(j)] = v[i];
            }
            volume.addArray(uniqueName(comp->first), k, interleaved);
            continue;
        }
        volume.addArray(uniqueName(columns[c].name), 1, columns[c].values);
        std::vector<double>().swap(columns[c].values);
    }
    (void)options; // no cells in a point list
    volume.finalize();
    return volume;
}

} // namespace slabcast
