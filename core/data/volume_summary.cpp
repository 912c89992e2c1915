// SPDX-License-Identifier: BSD-3-Clause
#include "data/volume_summary.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

namespace slabcast {

namespace {

std::string num(double v) {
    if (std::isnan(v)) return "-";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string jsonNumber(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string jsonString(std::string_view s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default:
            if (c < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                out += buf;
            } else {
                out += static_cast<char>(c);
            }
        }
    }
    return out + "\"";
}

std::string jsonVec(const glm::dvec3& v) {
    return "[" + jsonNumber(v.x) + ", " + jsonNumber(v.y) + ", " + jsonNumber(v.z) + "]";
}

std::map<CellType, std::size_t> countByType(const Cells& cells) {
    std::map<CellType, std::size_t> counts;
    for (CellType t : cells.types) ++counts[t];
    return counts;
}

} // namespace

std::string withThousands(std::uint64_t n) {
    std::string digits = std::to_string(n), out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

std::string humanBytes(std::uint64_t bytes) {
    static constexpr std::array<const char*, 5> kUnits = {"B", "KiB", "MiB", "GiB", "TiB"};
    double v = static_cast<double>(bytes);
    std::size_t u = 0;
    while (v >= 1024.0 && u + 1 < kUnits.size()) {
        v /= 1024.0;
        ++u;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, kUnits[u]);
    return buf;
}

std::string describeVolume(const Volume& v) {
    std::ostringstream out;
    out << "File:     " << v.sourcePath << "\n";
    out << "Format:   " << v.format << "\n";
    out << "Points:   " << withThousands(v.pointCount()) << "\n";
    out << "Cells:    " << withThousands(v.cells.size());
    if (!v.cells.empty()) {
        out << " (";
        bool first = true;
        for (auto [type, count] : countByType(v.cells)) {
            out << (first ? "" : ", ") << cellTypeName(type) << " " << withThousands(count);
            first = false;
        }
        out << ")";
    }
    if (!v.skippedCells.empty())
        out << "; skipped " << withThousands(v.skippedCells.total())
            << " cells that Slabcast does not keep: " << v.skippedCells.describe();
    out << "\n";
    const Bounds& b = v.bounds();
    if (!b.isEmpty()) {
        out << "Bounds:   x " << num(b.min.x) << " .. " << num(b.max.x) << ",  y " << num(b.min.y) << " .. "
            << num(b.max.y) << ",  z " << num(b.min.z) << " .. " << num(b.max.z) << "\n";
        out << "Origin:   " << num(v.origin.x) << ", " << num(v.origin.y) << ", " << num(v.origin.z)
            << "  (points are stored relative to it)\n";
    }
    const SpacingStats& s = v.spacing();
    if (s.sampled > 0) {
        out << "Spacing:  nearest neighbour min " << num(s.min) << ", median " << num(s.median) << ", max "
            << num(s.max);
        if (s.min > 0.0) out << " (max/min " << num(s.max / s.min) << ")";
        out << ", over " << withThousands(s.sampled) << " points";
        if (s.duplicates > 0) out << "; " << withThousands(s.duplicates) << " exact duplicates";
        out << "\n";
    } else if (v.pointCount() > 1 && s.duplicates + 1 == v.pointCount()) {
        out << "Spacing:  none, all " << withThousands(v.pointCount()) << " points at one position ("
            << withThousands(s.duplicates) << " exact duplicates)\n";
    }
    out << "Fields:   " << v.fields.size() << "\n";
    std::size_t width = 4;
    for (const Field& f : v.fields) width = std::max(width, f.name.size());
    for (const Field& f : v.fields) {
        out << "  " << f.name << std::string(width - f.name.size() + 2, ' ') << num(f.stats.min) << " .. "
            << num(f.stats.max);
        if (f.stats.nanCount > 0) out << "  NaN " << withThousands(f.stats.nanCount);
        if (f.stats.infCount > 0) out << "  Inf " << withThousands(f.stats.infCount);
        out << "\n";
    }
    out << "Memory:   " << humanBytes(v.memoryBytes()) << "\n";
    for (const std::string& w : v.warnings) out << "Warning:  " << w << "\n";
    return out.str();
}

std::string volumeToJson(const Volume& v) {
    std::ostringstream out;
    out << "{\n";
    out << "  \"path\": " << jsonString(v.sourcePath) << ",\n";
    out << "  \"format\": " << jsonString(v.format) << ",\n";
    out << "  \"points\": " << v.pointCount() << ",\n";
    out << "  \"cells\": {\"total\": " << v.cells.size() << ", \"skipped\": " << v.skippedCells.total()
        << ", \"by_type\": {";
    bool first = true;
    for (auto [type, count] : countByType(v.cells)) {
        out << (first ? "" : ", ") << jsonString(cellTypeName(type)) << ": " << count;
        first = false;
    }
    out << "}, \"skipped_by_type\": [";
    first = true;
    for (const auto& [type, count] : v.skippedCells.byType) {
        out << (first ? "" : ", ") << "{\"scheme\": " << (type.scheme == CellTypeScheme::Gmsh ? "\"gmsh\"" : "\"vtk\"")
            << ", \"type\": " << type.id << ", \"name\": " << jsonString(skippedTypeName(type, false))
            << ", \"count\": " << count << "}";
        first = false;
    }
    out << "]},\n";
    out << "  \"bounds\": {\"min\": " << jsonVec(v.bounds().min) << ", \"max\": " << jsonVec(v.bounds().max)
        << "},\n";
    out << "  \"origin\": " << jsonVec(v.origin) << ",\n";
    const SpacingStats& s = v.spacing();
    out << "  \"spacing\": {\"sampled\": " << s.sampled << ", \"duplicates\": " << s.duplicates
        << ", \"min\": " << jsonNumber(s.min) << ", \"median\": " << jsonNumber(s.median)
        << ", \"max\": " << jsonNumber(s.max) << "},\n";
    out << "  \"fields\": [";
    for (std::size_t i = 0; i < v.fields.size(); ++i) {
        const Field& f = v.fields[i];
        out << (i ? ",\n" : "\n") << "    {\"name\": " << jsonString(f.name) << ", \"array\": " << jsonString(f.array)
            << ", \"component\": " << f.component << ", \"min\": " << jsonNumber(f.stats.min)
            << ", \"max\": " << jsonNumber(f.stats.max) << ", \"min_positive\": " << jsonNumber(f.stats.minPositive)
            << ", \"mean\": " << jsonNumber(f.stats.mean) << ", \"nan\": " << f.stats.nanCount
            << ", \"inf\": " << f.stats.infCount << "}";
    }
    out << (v.fields.empty() ? "],\n" : "\n  ],\n");
    out << "  \"memory_bytes\": " << v.memoryBytes() << ",\n";
    out << "  \"warnings\": [";
    for (std::size_t i = 0; i < v.warnings.size(); ++i) out << (i ? ", " : "") << jsonString(v.warnings[i]);
    out << "]\n}\n";
    return out.str();
}

} // namespace slabcast
