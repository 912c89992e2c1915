// SPDX-License-Identifier: BSD-3-Clause
// Reader of legacy VTK files ("# vtk DataFile Version x.y"), ASCII and BINARY (big-endian), versions 1.0 to 5.1.
//
// The file is a sequence of text keyword lines; in BINARY files each array's values follow its keyword line
// (after exactly one newline) as raw big-endian bytes. We walk the file with one cursor: text is tokenised
// with line numbers until the first binary block, after which line numbers mean nothing and errors name byte
// offsets instead. Every count a header states is checked against what the rest of the file can hold before
// anything is allocated for it.
#include "io/volume_reader.h"

#include "data/memory_budget.h"

#include "io/text_scanner.h"
#include "io/vtk_cell_types.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

namespace {

enum class DataType { Bit, UInt8, Int8, UInt16, Int16, UInt32, Int32, UInt64, Int64, Float32, Float64, String };

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

std::string upper(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return out;
}

bool isWord(std::string_view token, std::string_view word) { return upper(token) == word; }

// VTK writes "long" with the writer's sizeof(long); we assume LP64 (Linux, macOS), where it is 8 bytes.
// vtkIdType is always written as a 32-bit int in legacy files (vtkDataWriter converts it).
std::optional<DataType> parseDataType(std::string_view token) {
    const std::string t = lower(token);
    if (t == "bit") return DataType::Bit;
    if (t == "unsigned_char" || t == "vtktypeuint8") return DataType::UInt8;
    if (t == "char" || t == "signed_char" || t == "vtktypeint8") return DataType::Int8;
    if (t == "unsigned_short" || t == "vtktypeuint16") return DataType::UInt16;
    if (t == "short" || t == "vtktypeint16") return DataType::Int16;
    if (t == "unsigned_int" || t == "vtktypeuint32") return DataType::UInt32;
    if (t == "int" || t == "vtktypeint32" || t == "vtkidtype") return DataType::Int32;
    if (t == "unsigned_long" || t == "vtktypeuint64" || t == "unsigned_long_long") return DataType::UInt64;
    if (t == "long" || t == "vtktypeint64" || t == "long_long") return DataType::Int64;
    if (t == "float" || t == "vtktypefloat32") return DataType::Float32;
    if (t == "double" || t == "vtktypefloat64") return DataType::Float64;
    if (t == "string" || t == "utf8_string") return DataType::String;
    return std::nullopt;
}

std::size_t binarySize(DataType t) {
    switch (t) {
    case DataType::UInt8: case DataType::Int8: return 1;
    case DataType::UInt16: case DataType::Int16: return 2;
    case DataType::UInt32: case DataType::Int32: case DataType::Float32: return 4;
    case DataType::UInt64: case DataType::Int64: case DataType::Float64: return 8;
    case DataType::Bit: case DataType::String: return 0;
    }
    return 0;
}

bool isIntegral(DataType t) { return t != DataType::Float32 && t != DataType::Float64; }

// Array names are percent-encoded by VTK (a space is written "%20").
std::string decodeName(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
            out.push_back(static_cast<char>(hex(s[i + 1]) * 16 + hex(s[i + 2])));
            i += 2;
        } else {
            out.push_back(s[i]);
        }
    }
    return out;
}

enum class Dataset { StructuredPoints, StructuredGrid, RectilinearGrid, Polydata, UnstructuredGrid };

std::string_view datasetName(Dataset d) {
    switch (d) {
    case Dataset::StructuredPoints: return "STRUCTURED_POINTS";
    case Dataset::StructuredGrid: return "STRUCTURED_GRID";
    case Dataset::RectilinearGrid: return "RECTILINEAR_GRID";
    case Dataset::Polydata: return "POLYDATA";
    case Dataset::UnstructuredGrid: return "UNSTRUCTURED_GRID";
    }
    return "?";
}

/// Where something is, for messages: a line while line numbers are known, else a byte offset.
struct Where {
    bool byLine = true;
    std::uint64_t line = 1;
    std::size_t offset = 0;
};

/// Where an array's values are, so that an error about value `i` found later can name its line or byte.
struct Place {
    Where header;            ///< the keyword line
    bool binary = false;
    std::size_t start = 0;   ///< byte where the values start (binary) or where tokenising starts (ASCII)
    std::uint64_t line = 1;  ///< line at `start` (ASCII)
    bool byLine = true;      ///< ASCII values: name lines (false after a binary block)
    std::size_t elementSize = 0;
};

struct NamedArray {
    std::string name;
    int components = 1;
    std::vector<double> values;
};

enum class Section { None, Point, Cell };

// Points generated from a header alone (DIMENSIONS of STRUCTURED_POINTS, coordinate axes of a rectilinear grid)
// are not backed by bytes of the file; without data of that size we refuse more than this many.
constexpr std::uint64_t kMaxUnbackedPoints = std::uint64_t(1) << 24;
constexpr std::int64_t kMaxCount = std::int64_t(1) << 56;
constexpr std::int64_t kMaxComponents = 1 << 20;

class LegacyVtkParser {
public:
    LegacyVtkParser(const FileBuffer& file, const ReadOptions& options)
        : m_file(file), m_options(options), m_text(file.text()) {}

    Volume parse();

private:
    // ---- Tokens ----------------------------------------------------------------------------------------
    static bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

    void skipSpace() {
        while (m_pos < m_text.size() && isSpace(m_text[m_pos])) {
            if (m_text[m_pos] == '\n') ++m_line;
            ++m_pos;
        }
    }

    std::optional<std::string_view> nextToken() {
        skipSpace();
        m_tokStart = m_pos;
        m_tokLine = m_line;
        if (m_pos >= m_text.size()) return std::nullopt;
        while (m_pos < m_text.size() && !isSpace(m_text[m_pos])) ++m_pos;
        return m_text.substr(m_tokStart, m_pos - m_tokStart);
    }

    std::string_view token(std::string_view what) {
        auto t = nextToken();
        if (!t) failHere("expected " + std::string(what) + ", found the end of the file");
        return *t;
    }

    std::optional<std::string_view> peekToken() {
        const std::size_t pos = m_pos, tokStart = m_tokStart;
        const std::uint64_t line = m_line, tokLine = m_tokLine;
        auto t = nextToken();
        m_pos = pos;
        m_line = line;
        m_tokStart = tokStart;
        m_tokLine = tokLine;
        return t;
    }

    /// Whether another token follows on the current line.
    bool tokenOnThisLine() const {
        for (std::size_t p = m_pos; p < m_text.size(); ++p) {
            if (m_text[p] == '\n') return false;
            if (!isSpace(m_text[p])) return true;
        }
        return false;
    }

    std::int64_t integer(std::string_view what, std::int64_t lo, std::int64_t hi) {
        const std::string_view t = token(what);
        auto v = TextScanner::parseInt(t);
        if (!v) failHere("expected " + std::string(what) + " (an integer), found " + quotedToken(t));
        if (*v < lo || *v > hi)
            failHere("expected " + std::string(what) + " in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], found " + std::to_string(*v));
        return *v;
    }

    double number(std::string_view what) {
        const std::string_view t = token(what);
        auto v = TextScanner::parseDouble(t);
        if (!v) failHere("expected " + std::string(what) + " (a number), found " + quotedToken(t));
        return *v;
    }

    DataType dataType(std::string_view what) {
        const std::string_view t = token(what);
        auto type = parseDataType(t);
        if (!type)
            failHere("expected the data type of " + std::string(what) +
                     " (unsigned_char, char, short, int, long, float, double, vtktypeint64, ...), found " + quotedToken(t));
        return *type;
    }

    Where tokenWhere() const { return {m_linesKnown, m_tokLine, m_tokStart}; }
    Where hereWhere() const { return {m_linesKnown, m_line, m_pos}; }

    [[noreturn]] void failAt(const Where& w, const std::string& message) const {
        if (w.byLine) throw IoError::atLine(m_file.path(), w.line, message);
        throw IoError::atByte(m_file.path(), w.offset, message);
    }
    [[noreturn]] void failHere(const std::string& message) const { failAt(tokenWhere(), message); }

    /// Moves past the end of the keyword line; the binary block starts right after its newline.
    std::size_t startBinary() {
        while (m_pos < m_text.size() && (m_text[m_pos] == ' ' || m_text[m_pos] == '\t' || m_text[m_pos] == '\r'))
            ++m_pos;
        if (m_pos < m_text.size()) {
            if (m_text[m_pos] != '\n') {
                m_tokStart = m_pos;
                m_tokLine = m_line;
                failHere("expected the end of the keyword line before binary data, found " +
                         quotedToken(m_text.substr(m_pos, 8)));
            }
            ++m_pos;
            ++m_line;
        }
        m_linesKnown = false;
        return m_pos;
    }

    /// The location of value `index` of an array, found by re-reading the ASCII tokens (errors only).
    Where elementWhere(const Place& p, std::uint64_t index) const {
        if (p.binary) return {false, 0, p.start + static_cast<std::size_t>(index) * p.elementSize};
        std::size_t pos = p.start;
        std::uint64_t line = p.line;
        for (std::uint64_t i = 0;; ++i) {
            while (pos < m_text.size() && isSpace(m_text[pos])) {
                if (m_text[pos] == '\n') ++line;
                ++pos;
            }
            if (i == index || pos >= m_text.size()) return {p.byLine, line, pos};
            while (pos < m_text.size() && !isSpace(m_text[pos])) ++pos;
        }
    }

    // ---- Arrays ----------------------------------------------------------------------------------------
    /// An ASCII array of `count` numbers needs at least 2 * count - 1 bytes.
    void checkAsciiRoom(std::uint64_t count, const std::string& what) const {
        const std::uint64_t left = m_text.size() - m_pos;
        if (count > 0 && count - 1 >= left / 2 + (left % 2))
            failAt(tokenWhere(), "expected " + std::to_string(count) + " values for " + what +
                                     " (at least 2 bytes each as text), but only " + std::to_string(left) +
                                     " bytes remain");
    }

    template <class Out> void readBinaryValues(ByteCursor& cursor, DataType type, std::span<Out> out,
                                               std::string_view what) {
        switch (type) {
        case DataType::UInt8: cursor.readArray<std::uint8_t>(out, what); break;
        case DataType::Int8: cursor.readArray<std::int8_t>(out, what); break;
        case DataType::UInt16: cursor.readArray<std::uint16_t>(out, what); break;
        case DataType::Int16: cursor.readArray<std::int16_t>(out, what); break;
        case DataType::UInt32: cursor.readArray<std::uint32_t>(out, what); break;
        case DataType::Int32: cursor.readArray<std::int32_t>(out, what); break;
        case DataType::UInt64: cursor.readArray<std::uint64_t>(out, what); break;
        case DataType::Int64: cursor.readArray<std::int64_t>(out, what); break;
        case DataType::Float32: cursor.readArray<float>(out, what); break;
        case DataType::Float64: cursor.readArray<double>(out, what); break;
        case DataType::Bit: case DataType::String: break;
        }
    }

    void refuseType(DataType type, const std::string& what) const {
        if (type == DataType::Bit)
            failAt(tokenWhere(), "bit arrays are not supported (" + what + "); convert them to unsigned_char");
        if (type == DataType::String)
            failAt(tokenWhere(), "string arrays cannot be used as numbers (" + what + ")");
    }

    /// Reads `count` numbers of `type` at the cursor (the keyword line has just been read).
    template <class Out> std::vector<Out> readValues(DataType type, std::uint64_t count, const std::string& what,
                                                     Place* place = nullptr) {
        constexpr bool kIntegers = std::is_integral_v<Out>;
        refuseType(type, what);
        if (kIntegers && !isIntegral(type))
            failAt(tokenWhere(), what + " must have an integer type, found a floating-point type");
        Place p;
        p.header = tokenWhere();
        p.elementSize = binarySize(type);
        std::vector<Out> out;
        if (m_binary) {
            p.binary = true;
            p.start = startBinary();
            ByteCursor cursor(m_file, p.start, std::endian::big);
            cursor.require(count, p.elementSize, std::to_string(count) + " values for " + what);
            out.resize(static_cast<std::size_t>(count));
            readBinaryValues(cursor, type, std::span<Out>(out), what);
            m_pos = cursor.offset();
        } else {
            checkAsciiRoom(count, what);
            p.start = m_pos;
            p.line = m_line;
            p.byLine = m_linesKnown;
            out.resize(static_cast<std::size_t>(count));
            for (std::uint64_t i = 0; i < count; ++i) {
                auto t = nextToken();
                if (!t)
                    failHere("expected value " + std::to_string(i + 1) + " of " + std::to_string(count) + " of " +
                             what + ", found the end of the file");
                if constexpr (kIntegers) {
                    auto v = TextScanner::parseInt(*t);
                    if (!v)
                        failHere("expected value " + std::to_string(i + 1) + " of " + std::to_string(count) + " of " +
                                 what + " (an integer), found " + quotedToken(*t));
                    out[i] = static_cast<Out>(*v);
                } else {
                    auto v = TextScanner::parseDouble(*t);
                    if (!v)
                        failHere("expected value " + std::to_string(i + 1) + " of " + std::to_string(count) + " of " +
                                 what + " (a number), found " + quotedToken(*t));
                    out[i] = static_cast<Out>(*v);
                }
            }
        }
        if (place) *place = p;
        skipMetadata();
        return out;
    }

    /// Skips `count` values of `type` (string arrays included).
    void skipValues(DataType type, std::uint64_t count, const std::string& what) {
        if (type == DataType::Bit) refuseType(type, what);
        if (type == DataType::String) {
            skipStrings(count, what);
        } else if (m_binary) {
            ByteCursor cursor(m_file, startBinary(), std::endian::big);
            cursor.require(count, binarySize(type), std::to_string(count) + " values for " + what);
            m_pos = cursor.offset() + static_cast<std::size_t>(count) * binarySize(type);
        } else {
            checkAsciiRoom(count, what);
            for (std::uint64_t i = 0; i < count; ++i)
                if (!nextToken())
                    failHere("expected value " + std::to_string(i + 1) + " of " + std::to_string(count) + " of " +
                             what + ", found the end of the file");
        }
        skipMetadata();
    }

    // ASCII: one (percent-encoded) string per line. BINARY: each string has a big-endian length header whose
    // two top bits say its size (11: 1 byte, 10: 2 bytes, 01: 4 bytes, 00: 8 bytes), then its bytes.
    void skipStrings(std::uint64_t count, const std::string& what) {
        if (m_binary) {
            ByteCursor cursor(m_file, startBinary(), std::endian::big);
            cursor.require(count, 1, std::to_string(count) + " strings for " + what);
            for (std::uint64_t i = 0; i < count; ++i) {
                const std::uint8_t first = cursor.read<std::uint8_t>("the length of a string of " + what);
                std::uint64_t length = 0;
                switch (first >> 6) {
                case 3: length = first & 0x3f; break;
                case 2: cursor.seek(cursor.offset() - 1);
                    length = cursor.read<std::uint16_t>("the length of a string") & 0x3fff; break;
                case 1: cursor.seek(cursor.offset() - 1);
                    length = cursor.read<std::uint32_t>("the length of a string") & 0x3fffffff; break;
                default: cursor.seek(cursor.offset() - 1);
                    length = cursor.read<std::uint64_t>("the length of a string"); break;
                }
                cursor.require(length, 1, "string " + std::to_string(i + 1) + " of " + what);
                cursor.skip(static_cast<std::size_t>(length), "a string");
            }
            m_pos = cursor.offset();
        } else {
            (void)restOfLine();
            if (count > m_text.size() - m_pos)
                failHere("expected " + std::to_string(count) + " strings (one a line) for " + what + ", but only " +
                         std::to_string(m_text.size() - m_pos) + " bytes remain");
            for (std::uint64_t i = 0; i < count; ++i) {
                if (m_pos >= m_text.size())
                    failAt(hereWhere(), "expected string " + std::to_string(i + 1) + " of " + std::to_string(count) +
                                            " of " + what + ", found the end of the file");
                (void)restOfLine();
            }
        }
    }

    std::string_view restOfLine() {
        const std::size_t start = m_pos;
        while (m_pos < m_text.size() && m_text[m_pos] != '\n') ++m_pos;
        std::string_view line = m_text.substr(start, m_pos - start);
        if (m_pos < m_text.size()) {
            ++m_pos;
            ++m_line;
        }
        return line;
    }

    // VTK 5.1 may follow any array with "METADATA" and lines of COMPONENT_NAMES / INFORMATION up to an
    // empty line. We do not use it.
    void skipMetadata() {
        auto t = peekToken();
        if (!t || !isWord(*t, "METADATA")) return;
        (void)nextToken();
        (void)restOfLine();
        while (m_pos < m_text.size()) {
            const std::string_view line = restOfLine();
            if (std::all_of(line.begin(), line.end(), [](char c) { return isSpace(c); })) break;
        }
    }

    std::int64_t count(std::string_view what) { return integer(what, 0, kMaxCount); }

    std::uint64_t product(std::uint64_t a, std::uint64_t b, const std::string& what) {
        if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) failHere(what + " overflows 64 bits");
        return a * b;
    }

    // ---- Sections --------------------------------------------------------------------------------------
    void readHeader();
    void readPoints();
    void readCells(bool polydata, std::string_view keyword);
    void readCellTypes();
    void readCoordinates(int axis);
    void readAttributeSection(bool point);
    void readField();
    void readAttribute(std::string_view keyword);
    void addArray(NamedArray array);
    std::uint64_t knownPointCount(const Where& where, std::string_view keyword) const;
    std::optional<std::uint64_t> knownCellCount() const;

    std::vector<glm::dvec3> buildPoints();
    void buildUnstructuredCells(std::uint64_t pointCount, Cells& cells, std::vector<std::uint64_t>& kept);
    void readPolyhedron(std::size_t cell, std::uint64_t pointCount, std::vector<std::uint32_t>& points,
                        std::vector<std::uint32_t>& faces);
    Cells buildStructuredCells(CellType type) const;

    const FileBuffer& m_file;
    const ReadOptions& m_options;
    std::string_view m_text;
    std::size_t m_pos = 0;
    std::uint64_t m_line = 1;
    std::size_t m_tokStart = 0;
    std::uint64_t m_tokLine = 1;
    bool m_linesKnown = true;
    bool m_binary = false;

    std::string m_version;
    int m_major = 0;
    Dataset m_dataset = Dataset::UnstructuredGrid;
    Where m_datasetWhere;

    // Geometry.
    std::optional<std::array<std::uint64_t, 3>> m_dims;
    Where m_dimsWhere;
    glm::dvec3 m_origin{0.0}, m_spacing{1.0};
    Where m_originWhere, m_spacingWhere;
    std::optional<std::vector<double>> m_points; // 3 per point
    Place m_pointsPlace;
    std::array<std::optional<std::vector<double>>, 3> m_axes;
    std::array<Place, 3> m_axesPlace;

    // Unstructured cells: cell i has nodes m_cellValues[m_cellBegin[i] .. m_cellBegin[i] + m_cellSize[i]).
    bool m_haveCells = false;
    std::vector<std::int64_t> m_cellValues;
    std::vector<std::uint64_t> m_cellBegin;
    std::vector<std::uint32_t> m_cellSize;
    Place m_cellsPlace;
    std::optional<std::vector<std::int64_t>> m_cellTypes;
    Place m_cellTypesPlace;
    std::uint64_t m_polyCells = 0;
    std::vector<std::string> m_polySections;

    // Attributes.
    Section m_section = Section::None;
    std::uint64_t m_sectionCount = 0;
    Where m_sectionWhere;
    SkippedCells m_skipped;
    std::vector<NamedArray> m_pointArrays, m_cellArrays;
    std::vector<std::string> m_warnings;
};

void LegacyVtkParser::readHeader() {
    if (m_text.empty()) throw IoError::atLine(m_file.path(), 1, "the file is empty, expected '# vtk DataFile Version x.y'");
    const std::string_view first = restOfLine();
    std::string_view trimmed = first;
    while (!trimmed.empty() && isSpace(trimmed.back())) trimmed.remove_suffix(1);
    constexpr std::string_view kMagic = "# vtk datafile version";
    if (trimmed.size() < kMagic.size() || lower(trimmed.substr(0, kMagic.size())) != kMagic)
        throw IoError::atLine(m_file.path(), 1, "expected '# vtk DataFile Version x.y', found " + quotedToken(trimmed));
    std::string_view version = trimmed.substr(kMagic.size());
    while (!version.empty() && isSpace(version.front())) version.remove_prefix(1);
    m_version = std::string(version);
    const std::size_t dot = version.find('.');
    auto major = TextScanner::parseInt(version.substr(0, dot));
    auto minor = dot == std::string_view::npos ? std::optional<std::int64_t>(0)
                                               : TextScanner::parseInt(version.substr(dot + 1));
    if (!major || !minor || *major < 1 || *minor < 0)
        throw IoError::atLine(m_file.path(), 1, "expected a version number like 3.0 after 'Version', found " +
                                                    quotedToken(version));
    if (*major > 5 || (*major == 5 && *minor > 1))
        throw IoError::atLine(m_file.path(), 1, "version " + m_version +
                                                    " is newer than 5.1, the newest legacy VTK version this reader knows");
    m_major = static_cast<int>(*major);

    if (m_pos >= m_text.size())
        throw IoError::atLine(m_file.path(), 2, "expected the title line, found the end of the file");
    (void)restOfLine(); // title: free text

    const std::string_view encoding = token("ASCII or BINARY");
    if (isWord(encoding, "BINARY")) {
        m_binary = true;
    } else if (!isWord(encoding, "ASCII")) {
        failHere("expected ASCII or BINARY, found " + quotedToken(encoding));
    }

    const std::string_view keyword = token("DATASET");
    if (isWord(keyword, "FIELD"))
        failHere("the file holds only FIELD data (a vtkDataObject), no data set with points");
    if (!isWord(keyword, "DATASET")) failHere("expected DATASET, found " + quotedToken(keyword));
    const std::string_view type = token("the DATASET type");
    m_datasetWhere = tokenWhere();
    const std::string t = upper(type);
    if (t == "STRUCTURED_POINTS") m_dataset = Dataset::StructuredPoints;
    else if (t == "STRUCTURED_GRID") m_dataset = Dataset::StructuredGrid;
    else if (t == "RECTILINEAR_GRID") m_dataset = Dataset::RectilinearGrid;
    else if (t == "POLYDATA") m_dataset = Dataset::Polydata;
    else if (t == "UNSTRUCTURED_GRID") m_dataset = Dataset::UnstructuredGrid;
    else
        failHere("expected a DATASET type (STRUCTURED_POINTS, STRUCTURED_GRID, RECTILINEAR_GRID, POLYDATA, "
                 "UNSTRUCTURED_GRID), found " + quotedToken(type));
}

void LegacyVtkParser::readPoints() {
    const Where where = tokenWhere();
    if (m_points) failAt(where, "a second POINTS section");
    const std::uint64_t n = static_cast<std::uint64_t>(count("the number of POINTS"));
    // Memory first: a count no memory can hold is refused by what it needs, whatever else is wrong with it.
    if (auto shortfall = pointMemoryShortfall(n)) failHere("POINTS " + std::to_string(n) + ": " + *shortfall);
    if (n > std::numeric_limits<std::uint32_t>::max())
        failHere("POINTS " + std::to_string(n) + " is more than the 4294967295 points a volume can index");
    const DataType type = dataType("POINTS");
    m_points = readValues<double>(type, 3 * n, "POINTS (" + std::to_string(n) + " points x 3 coordinates)",
                                  &m_pointsPlace);
    m_pointsPlace.header = where;
}

// Before 5.0: "CELLS n size" and `size` integers, each cell its node count and nodes.
// 5.x: "CELLS n m", then "OFFSETS type" with n offsets and "CONNECTIVITY type" with m node ids.
void LegacyVtkParser::readCells(bool polydata, std::string_view keyword) {
    const Where where = tokenWhere();
    const std::string kw(keyword);
    if (!polydata && m_haveCells) failAt(where, "a second CELLS section");
    const std::uint64_t n = static_cast<std::uint64_t>(count("the number of " + kw));
    const std::uint64_t size = static_cast<std::uint64_t>(count("the size of " + kw));
    auto next = peekToken();
    const bool modern = next && isWord(*next, "OFFSETS");

    std::uint64_t cellCount = 0;
    std::vector<std::int64_t> values;
    std::vector<std::uint64_t> begin;
    std::vector<std::uint32_t> sizes;
    Place place;
    if (modern) {
        (void)nextToken();
        const DataType offType = dataType("OFFSETS");
        Place offPlace;
        const auto offsets = readValues<std::int64_t>(offType, n, kw + " OFFSETS", &offPlace);
        const std::string_view conn = token("CONNECTIVITY after OFFSETS");
        if (!isWord(conn, "CONNECTIVITY")) failHere("expected CONNECTIVITY after OFFSETS, found " + quotedToken(conn));
        const DataType connType = dataType("CONNECTIVITY");
        values = readValues<std::int64_t>(connType, size, kw + " CONNECTIVITY", &place);
        cellCount = n == 0 ? 0 : n - 1;
        if (n > 0 && offsets[0] != 0) failAt(elementWhere(offPlace, 0), kw + " OFFSETS must start at 0, found " +
                                                                              std::to_string(offsets[0]));
        if (n > 0 && static_cast<std::uint64_t>(offsets[n - 1]) != size)
            failAt(elementWhere(offPlace, n - 1), "the last of " + kw + " OFFSETS is " + std::to_string(offsets[n - 1]) +
                                                      ", but CONNECTIVITY has " + std::to_string(size) + " values");
        if (!polydata) {
            begin.resize(cellCount);
            sizes.resize(cellCount);
        }
        for (std::uint64_t i = 0; i < cellCount; ++i) {
            if (offsets[i + 1] < offsets[i] || offsets[i + 1] - offsets[i] > std::numeric_limits<std::uint32_t>::max())
                failAt(elementWhere(offPlace, i + 1), kw + " OFFSETS decrease at cell " + std::to_string(i) + " (" +
                                                          std::to_string(offsets[i]) + " then " +
                                                          std::to_string(offsets[i + 1]) + ")");
            if (!polydata) {
                begin[i] = static_cast<std::uint64_t>(offsets[i]);
                sizes[i] = static_cast<std::uint32_t>(offsets[i + 1] - offsets[i]);
            }
        }
    } else {
        if (m_major >= 5)
            failAt(where, "expected OFFSETS after " + kw + " in a version " + m_version + " file, found " +
                              (next ? quotedToken(*next) : std::string("the end of the file")));
        if (n > size)
            failAt(where, kw + " claims " + std::to_string(n) + " cells in " + std::to_string(size) +
                              " values; each cell needs at least one value");
        // Before 5.0, binary cell lists are always 32-bit ints.
        values = readValues<std::int64_t>(m_binary ? DataType::Int32 : DataType::Int64, size,
                                          kw + " (" + std::to_string(n) + " cells in " + std::to_string(size) + " values)",
                                          &place);
        cellCount = n;
        if (!polydata) {
            begin.resize(cellCount);
            sizes.resize(cellCount);
        }
        std::uint64_t k = 0;
        for (std::uint64_t i = 0; i < cellCount; ++i) {
            if (k >= size)
                failAt(elementWhere(place, size == 0 ? 0 : size - 1),
                       kw + " ends after " + std::to_string(i) + " of " + std::to_string(n) + " cells");
            const std::int64_t nodes = values[k];
            if (nodes < 0 || static_cast<std::uint64_t>(nodes) > size - k - 1)
                failAt(elementWhere(place, k), "cell " + std::to_string(i) + " of " + kw + " claims " +
                                                   std::to_string(nodes) + " nodes, but only " +
                                                   std::to_string(size - k - 1) + " values remain in the section");
            if (!polydata) {
                begin[i] = k + 1;
                sizes[i] = static_cast<std::uint32_t>(nodes);
            }
            k += 1 + static_cast<std::uint64_t>(nodes);
        }
        if (k != size)
            failAt(elementWhere(place, k), kw + " has " + std::to_string(size - k) + " values left over after its " +
                                               std::to_string(n) + " cells");
    }
    place.header = where;

    if (polydata) {
        m_polyCells += cellCount;
        // POLYDATA's sections as VTK's general kinds (the file does not say which are single vertices, lines or
        // triangles).
        m_skipped.add(CellTypeScheme::Vtk, kw == "VERTICES" ? 1 : kw == "LINES" ? 4 : kw == "POLYGONS" ? 7 : 6,
                      cellCount);
        m_polySections.push_back(std::to_string(cellCount) + " " + lower(kw));
        return;
    }
    m_haveCells = true;
    m_cellValues = std::move(values);
    m_cellBegin = std::move(begin);
    m_cellSize = std::move(sizes);
    m_cellsPlace = place;
}

void LegacyVtkParser::readCellTypes() {
    const Where where = tokenWhere();
    if (m_cellTypes) failAt(where, "a second CELL_TYPES section");
    const std::uint64_t n = static_cast<std::uint64_t>(count("the number of CELL_TYPES"));
    m_cellTypes = readValues<std::int64_t>(m_binary ? DataType::Int32 : DataType::Int64, n, "CELL_TYPES",
                                           &m_cellTypesPlace);
    m_cellTypesPlace.header = where;
}

void LegacyVtkParser::readCoordinates(int axis) {
    static constexpr const char* kNames[] = {"X_COORDINATES", "Y_COORDINATES", "Z_COORDINATES"};
    const Where where = tokenWhere();
    if (m_axes[axis]) failAt(where, std::string("a second ") + kNames[axis] + " section");
    const std::uint64_t n = static_cast<std::uint64_t>(count(std::string("the number of ") + kNames[axis]));
    const DataType type = dataType(kNames[axis]);
    m_axes[axis] = readValues<double>(type, n, kNames[axis], &m_axesPlace[axis]);
    m_axesPlace[axis].header = where;
    for (std::uint64_t i = 0; i < n; ++i)
        if (!std::isfinite((*m_axes[axis])[i]))
            failAt(elementWhere(m_axesPlace[axis], i), std::string(kNames[axis]) + " value " + std::to_string(i) +
                                                           " is not finite");
}

std::uint64_t LegacyVtkParser::knownPointCount(const Where& where, std::string_view keyword) const {
    switch (m_dataset) {
    case Dataset::StructuredPoints:
    case Dataset::RectilinearGrid:
        if (m_dims) return (*m_dims)[0] * (*m_dims)[1] * (*m_dims)[2];
        break;
    default:
        if (m_points) return m_points->size() / 3;
        break;
    }
    failAt(where, std::string(keyword) + " comes before the points of the data set (" +
                      (m_dataset == Dataset::StructuredPoints || m_dataset == Dataset::RectilinearGrid ? "DIMENSIONS"
                                                                                                       : "POINTS") +
                      ")");
}

std::optional<std::uint64_t> LegacyVtkParser::knownCellCount() const {
    switch (m_dataset) {
    case Dataset::UnstructuredGrid:
        if (m_haveCells) return m_cellBegin.size();
        return std::nullopt;
    case Dataset::Polydata: return m_polyCells;
    default:
        if (!m_dims) return std::nullopt;
        std::uint64_t c = 1;
        for (std::uint64_t d : *m_dims) c *= std::max<std::uint64_t>(d, 2) - 1;
        return c;
    }
}

void LegacyVtkParser::readAttributeSection(bool point) {
    const Where where = tokenWhere();
    const std::string kw = point ? "POINT_DATA" : "CELL_DATA";
    const std::uint64_t n = static_cast<std::uint64_t>(count("the number of " + kw + " tuples"));
    if (point) {
        const std::uint64_t expected = knownPointCount(where, kw);
        if (n != expected)
            failAt(where, "POINT_DATA " + std::to_string(n) + " does not match the " + std::to_string(expected) +
                              " points of the data set");
    } else {
        auto expected = knownCellCount();
        if (!expected) failAt(where, "CELL_DATA comes before the cells of the data set");
        if (n != *expected)
            failAt(where, "CELL_DATA " + std::to_string(n) + " does not match the " + std::to_string(*expected) +
                              " cells of the data set");
    }
    m_section = point ? Section::Point : Section::Cell;
    m_sectionCount = n;
    m_sectionWhere = where;
}

void LegacyVtkParser::addArray(NamedArray array) {
    (m_section == Section::Point ? m_pointArrays : m_cellArrays).push_back(std::move(array));
}

void LegacyVtkParser::readField() {
    (void)token("the name of the FIELD");
    const std::int64_t arrays = integer("the number of FIELD arrays", 0, kMaxCount);
    const bool attribute = m_section != Section::None;
    for (std::int64_t a = 0; a < arrays; ++a) {
        const std::string name = decodeName(token("the name of FIELD array " + std::to_string(a + 1)));
        if (name == "NULL_ARRAY") continue; // VTK writes this for an array slot that holds nothing
        const std::int64_t comps = integer("the component count of FIELD array '" + name + "'", 1, kMaxComponents);
        const std::uint64_t tuples = static_cast<std::uint64_t>(count("the tuple count of FIELD array '" + name + "'"));
        const DataType type = dataType("FIELD array '" + name + "'");
        const std::uint64_t total = product(tuples, static_cast<std::uint64_t>(comps), "FIELD array '" + name + "'");
        const std::string what = "FIELD array '" + name + "' (" + std::to_string(tuples) + " tuples x " +
                                 std::to_string(comps) + " components)";
        if (!attribute) { // field data of the whole data set: metadata, not per point
            skipValues(type, total, what);
            continue;
        }
        if (type == DataType::String) {
            m_warnings.push_back("string array '" + name + "' skipped (only numbers become fields)");
            skipValues(type, total, what);
            continue;
        }
        if (tuples != m_sectionCount) {
            m_warnings.push_back("FIELD array '" + name + "' has " + std::to_string(tuples) + " tuples, not one per " +
                                 (m_section == Section::Point ? "point" : "cell") + " (" +
                                 std::to_string(m_sectionCount) + "): skipped");
            skipValues(type, total, what);
            continue;
        }
        NamedArray array{name, static_cast<int>(comps), readValues<double>(type, total, what)};
        addArray(std::move(array));
    }
}

void LegacyVtkParser::readAttribute(std::string_view keyword) {
    const std::string kw(keyword);
    const std::uint64_t n = m_sectionCount;
    if (kw == "LOOKUP_TABLE") { // a colour table: 4 components per entry, unsigned char when binary
        const std::string name = decodeName(token("the name of the LOOKUP_TABLE"));
        const std::uint64_t size = static_cast<std::uint64_t>(count("the size of LOOKUP_TABLE '" + name + "'"));
        skipValues(m_binary ? DataType::UInt8 : DataType::Float32, product(size, 4, "LOOKUP_TABLE"),
                   "LOOKUP_TABLE '" + name + "'");
        return;
    }
    const std::string name = decodeName(token("the name of the " + kw + " array"));
    const std::string what = kw + " '" + name + "'";
    if (kw == "SCALARS") {
        const DataType type = dataType(what);
        std::int64_t comps = 1;
        if (tokenOnThisLine()) comps = integer("the component count of " + what, 1, kMaxComponents);
        if (auto t = peekToken(); t && isWord(*t, "LOOKUP_TABLE")) {
            (void)nextToken();
            (void)token("the name of the lookup table of " + what);
        }
        const std::uint64_t total = product(n, static_cast<std::uint64_t>(comps), what);
        addArray({name, static_cast<int>(comps), readValues<double>(type, total, what)});
        return;
    }
    if (kw == "COLOR_SCALARS") { // floats in [0, 1] as text, unsigned chars (0..255) when binary
        const std::int64_t comps = integer("the component count of " + what, 1, kMaxComponents);
        const std::uint64_t total = product(n, static_cast<std::uint64_t>(comps), what);
        std::vector<double> values = readValues<double>(m_binary ? DataType::UInt8 : DataType::Float32, total, what);
        if (m_binary)
            for (double& v : values) v /= 255.0;
        addArray({name, static_cast<int>(comps), std::move(values)});
        return;
    }
    int comps = 1;
    bool keep = true;
    if (kw == "VECTORS" || kw == "NORMALS") comps = 3;
    else if (kw == "TENSORS") comps = 9;
    else if (kw == "TENSORS6") comps = 6;
    else if (kw == "TEXTURE_COORDINATES") comps = static_cast<int>(integer("the dimension of " + what, 1, 3));
    else if (kw == "HIGHER_ORDER_DEGREES") { comps = 3; keep = false; }
    const DataType type = dataType(what);
    const std::uint64_t total = product(n, static_cast<std::uint64_t>(comps), what);
    if (!keep || type == DataType::String) {
        skipValues(type, total, what);
        return;
    }
    addArray({name, comps, readValues<double>(type, total, what)});
}

// ---- Assembly ------------------------------------------------------------------------------------------

std::vector<glm::dvec3> LegacyVtkParser::buildPoints() {
    std::vector<glm::dvec3> points;
    const bool structured = m_dataset == Dataset::StructuredPoints || m_dataset == Dataset::RectilinearGrid;
    if (!structured) {
        if (!m_points) failAt(hereWhere(), std::string(datasetName(m_dataset)) + " has no POINTS section");
        const std::vector<double>& p = *m_points;
        const std::size_t n = p.size() / 3;
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c)
                if (!std::isfinite(p[3 * i + c]))
                    failAt(elementWhere(m_pointsPlace, 3 * i + c),
                           "point " + std::to_string(i) + " has a non-finite coordinate (" + std::to_string(p[3 * i]) +
                               ", " + std::to_string(p[3 * i + 1]) + ", " + std::to_string(p[3 * i + 2]) + ")");
        if (const auto far = findFarPoint(n, [&](std::size_t i) { return glm::dvec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]); }))
            failAt(elementWhere(m_pointsPlace, 3 * far->index), far->message);
        if (m_dataset == Dataset::StructuredGrid) {
            if (!m_dims) failAt(m_datasetWhere, "STRUCTURED_GRID has no DIMENSIONS");
            const std::uint64_t expected = (*m_dims)[0] * (*m_dims)[1] * (*m_dims)[2];
            if (expected != n)
                failAt(m_pointsPlace.header, "POINTS has " + std::to_string(n) + " points, but DIMENSIONS " +
                                                 std::to_string((*m_dims)[0]) + " " + std::to_string((*m_dims)[1]) +
                                                 " " + std::to_string((*m_dims)[2]) + " need " +
                                                 std::to_string(expected));
        }
        points.resize(n);
        for (std::size_t i = 0; i < n; ++i) points[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2]};
        return points;
    }

    if (!m_dims) failAt(m_datasetWhere, std::string(datasetName(m_dataset)) + " has no DIMENSIONS");
    const auto& d = *m_dims;
    const std::uint64_t n = d[0] * d[1] * d[2];
    if (n > kMaxUnbackedPoints && m_pointArrays.empty() && m_cellArrays.empty())
        failAt(m_dimsWhere, "DIMENSIONS describe " + std::to_string(n) +
                                " points but the file has no data for them; refusing to generate more than " +
                                std::to_string(kMaxUnbackedPoints) + " points from the header alone");
    std::array<std::vector<double>, 3> axis;
    if (m_dataset == Dataset::RectilinearGrid) {
        static constexpr const char* kNames[] = {"X_COORDINATES", "Y_COORDINATES", "Z_COORDINATES"};
        for (int a = 0; a < 3; ++a) {
            if (!m_axes[a]) failAt(m_datasetWhere, std::string("RECTILINEAR_GRID has no ") + kNames[a]);
            if (m_axes[a]->size() != d[a])
                failAt(m_axesPlace[a].header, std::string(kNames[a]) + " has " + std::to_string(m_axes[a]->size()) +
                                                  " values, but DIMENSIONS says " + std::to_string(d[a]));
            axis[a] = *m_axes[a];
        }
    } else {
        if (!std::isfinite(m_origin.x) || !std::isfinite(m_origin.y) || !std::isfinite(m_origin.z))
            failAt(m_originWhere, "ORIGIN is not finite");
        if (!std::isfinite(m_spacing.x) || !std::isfinite(m_spacing.y) || !std::isfinite(m_spacing.z))
            failAt(m_spacingWhere, "SPACING is not finite");
        for (int a = 0; a < 3; ++a) {
            axis[a].resize(d[a]);
            for (std::uint64_t i = 0; i < d[a]; ++i) axis[a][i] = m_origin[a] + m_spacing[a] * static_cast<double>(i);
            // An absurd ORIGIN (-6.9e152 from a damaged header) swallows the spacing: every point the same.
            if (d[a] > 1 && m_spacing[a] != 0.0 && axis[a][1] == axis[a][0])
            {
                char text[96];
                std::snprintf(text, sizeof text, "ORIGIN %g is so large against SPACING %g", m_origin[a], m_spacing[a]);
                failAt(m_originWhere, std::string(text) + " that the grid's points coincide (a damaged header?)");
            }
        }
    }
    points.resize(n);
    std::size_t i = 0;
    for (std::uint64_t k = 0; k < d[2]; ++k)
        for (std::uint64_t j = 0; j < d[1]; ++j)
            for (std::uint64_t x = 0; x < d[0]; ++x) points[i++] = {axis[0][x], axis[1][j], axis[2][k]};
    return points;
}

void LegacyVtkParser::buildUnstructuredCells(std::uint64_t pointCount, Cells& cells, std::vector<std::uint64_t>& kept) {
    if (!m_haveCells) {
        if (m_cellTypes && !m_cellTypes->empty())
            failAt(m_cellTypesPlace.header, "CELL_TYPES without a CELLS section");
        return;
    }
    const std::size_t n = m_cellBegin.size();
    if (!m_cellTypes) failAt(m_cellsPlace.header, "CELLS has no CELL_TYPES section");
    if (m_cellTypes->size() != n)
        failAt(m_cellTypesPlace.header, "CELL_TYPES has " + std::to_string(m_cellTypes->size()) +
                                            " entries, but CELLS has " + std::to_string(n) + " cells");
    std::vector<std::uint32_t> corners, faces;
    for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t vtkType = (*m_cellTypes)[i];
        const VtkCellInfo info = vtkCellInfo(vtkType);
        if (info.kind == VtkCellKind::Unknown)
            failAt(elementWhere(m_cellTypesPlace, i),
                   "cell " + std::to_string(i) + " has unknown VTK cell type " + std::to_string(vtkType));
        if (info.kind == VtkCellKind::Skipped) {
            m_skipped.add(CellTypeScheme::Vtk, static_cast<int>(vtkType));
            continue;
        }
        if (info.type == CellType::Polyhedron) {
            readPolyhedron(i, pointCount, corners, faces);
            cells.addPolyhedron(corners, faces);
            kept.push_back(i);
            continue;
        }
        const int needed = cornerCount(info.type);
        const std::uint32_t nodes = m_cellSize[i];
        if (nodes < static_cast<std::uint32_t>(needed))
            failAt(elementWhere(m_cellsPlace, m_cellBegin[i]),
                   "cell " + std::to_string(i) + " (VTK type " + std::to_string(vtkType) + ", " +
                       std::string(cellTypeName(info.type)) + ") has " + std::to_string(nodes) +
                       " nodes, expected at least " + std::to_string(needed));
        if (const auto problem = linearNodeCountProblem(vtkType, nodes))
            failAt(elementWhere(m_cellsPlace, m_cellBegin[i]), "cell " + std::to_string(i) + " " + *problem);
        corners.resize(static_cast<std::size_t>(needed));
        for (std::uint32_t j = 0; j < nodes; ++j) {
            const std::int64_t v = m_cellValues[m_cellBegin[i] + j];
            if (v < 0 || static_cast<std::uint64_t>(v) >= pointCount)
                failAt(elementWhere(m_cellsPlace, m_cellBegin[i] + j),
                       "cell " + std::to_string(i) + " (" + std::string(cellTypeName(info.type)) +
                           ") refers to point " + std::to_string(v) + ", but the file has " +
                           std::to_string(pointCount) + " points");
            if (j < static_cast<std::uint32_t>(needed)) corners[j] = static_cast<std::uint32_t>(v);
        }
        cells.add(info.type, corners);
        kept.push_back(i);
    }
}

// VTK's legacy writer stores a polyhedron's faces in its CELLS entry (every version, 5.1's OFFSETS and
// CONNECTIVITY included): its face count, then each face's corner count and corners. The cell's points are
// the distinct corners, in the order they first appear.
void LegacyVtkParser::readPolyhedron(std::size_t cell, std::uint64_t pointCount, std::vector<std::uint32_t>& points,
                                     std::vector<std::uint32_t>& faces) {
    points.clear();
    faces.clear();
    const std::uint64_t begin = m_cellBegin[cell], size = m_cellSize[cell];
    const std::string what = "cell " + std::to_string(cell) + " (polyhedron, VTK type 42)";
    if (size == 0) failAt(elementWhere(m_cellsPlace, begin), what + " has no face count");
    const std::int64_t count = m_cellValues[begin];
    if (count < 4 || static_cast<std::uint64_t>(count) > size - 1)
        failAt(elementWhere(m_cellsPlace, begin), what + " claims " + std::to_string(count) +
                                                      " faces, expected at least 4 and at most the " +
                                                      std::to_string(size - 1) + " values of its entry");
    std::uint64_t k = 1;
    for (std::int64_t f = 0; f < count; ++f) {
        if (k >= size)
            failAt(elementWhere(m_cellsPlace, begin + size - 1),
                   what + " ends after " + std::to_string(f) + " of its " + std::to_string(count) + " faces");
        const std::int64_t corners = m_cellValues[begin + k];
        if (corners < 3 || static_cast<std::uint64_t>(corners) > size - k - 1)
            failAt(elementWhere(m_cellsPlace, begin + k),
                   what + ": face " + std::to_string(f) + " claims " + std::to_string(corners) +
                       " corners, expected at least 3 and at most the " + std::to_string(size - k - 1) +
                       " values left in the entry");
        faces.push_back(static_cast<std::uint32_t>(corners));
        for (std::int64_t j = 1; j <= corners; ++j) {
            const std::int64_t v = m_cellValues[begin + k + static_cast<std::uint64_t>(j)];
            if (v < 0 || static_cast<std::uint64_t>(v) >= pointCount)
                failAt(elementWhere(m_cellsPlace, begin + k + static_cast<std::uint64_t>(j)),
                       what + ": face " + std::to_string(f) + " refers to point " + std::to_string(v) +
                           ", but the file has " + std::to_string(pointCount) + " points");
            const auto p = static_cast<std::uint32_t>(v);
            faces.push_back(p);
            if (std::find(points.begin(), points.end(), p) == points.end()) points.push_back(p);
        }
        k += 1 + static_cast<std::uint64_t>(corners);
    }
    if (k != size)
        failAt(elementWhere(m_cellsPlace, begin + k),
               what + " has " + std::to_string(size - k) + " values left over after its " + std::to_string(count) +
                   " faces");
}

// Cells of a structured grid, x fastest. Axes with one point are clamped, so a flat grid still gives every
// cell its centre (used for cell data); such cells are not stored as volume cells.
Cells LegacyVtkParser::buildStructuredCells(CellType type) const {
    Cells cells;
    const auto& d = *m_dims;
    const std::uint64_t cx = std::max<std::uint64_t>(d[0], 2) - 1, cy = std::max<std::uint64_t>(d[1], 2) - 1,
                        cz = std::max<std::uint64_t>(d[2], 2) - 1;
    const std::uint64_t n = cx * cy * cz;
    cells.types.reserve(n);
    cells.offsets.reserve(n + 1);
    cells.connectivity.reserve(n * 8);
    auto index = [&](std::uint64_t i, std::uint64_t j, std::uint64_t k) {
        return static_cast<std::uint32_t>(i + d[0] * (j + d[1] * k));
    };
    for (std::uint64_t k = 0; k < cz; ++k)
        for (std::uint64_t j = 0; j < cy; ++j)
            for (std::uint64_t i = 0; i < cx; ++i) {
                const std::uint64_t i1 = std::min(i + 1, d[0] - 1), j1 = std::min(j + 1, d[1] - 1),
                                    k1 = std::min(k + 1, d[2] - 1);
                std::array<std::uint32_t, 8> c;
                if (type == CellType::Voxel)
                    c = {index(i, j, k), index(i1, j, k), index(i, j1, k), index(i1, j1, k),
                         index(i, j, k1), index(i1, j, k1), index(i, j1, k1), index(i1, j1, k1)};
                else
                    c = {index(i, j, k), index(i1, j, k), index(i1, j1, k), index(i, j1, k),
                         index(i, j, k1), index(i1, j, k1), index(i1, j1, k1), index(i, j1, k1)};
                cells.add(type, c);
            }
    return cells;
}

Volume LegacyVtkParser::parse() {
    readHeader();
    const bool structured = m_dataset != Dataset::UnstructuredGrid && m_dataset != Dataset::Polydata;
    for (;;) {
        auto t = nextToken();
        if (!t) break;
        const std::string kw = upper(*t);
        const Where where = tokenWhere();
        auto wrongDataset = [&] {
            failAt(where, kw + " does not belong in a DATASET " + std::string(datasetName(m_dataset)));
        };
        auto geometryAfterData = [&] {
            if (m_section != Section::None) failAt(where, kw + " after the POINT_DATA or CELL_DATA section");
        };
        if (kw == "FIELD") {
            readField();
        } else if (kw == "POINT_DATA") {
            readAttributeSection(true);
        } else if (kw == "CELL_DATA") {
            readAttributeSection(false);
        } else if (kw == "SCALARS" || kw == "COLOR_SCALARS" || kw == "LOOKUP_TABLE" || kw == "VECTORS" ||
                   kw == "NORMALS" || kw == "TEXTURE_COORDINATES" || kw == "TENSORS" || kw == "TENSORS6" ||
                   kw == "GLOBAL_IDS" || kw == "PEDIGREE_IDS" || kw == "EDGE_FLAGS" || kw == "HIGHER_ORDER_DEGREES") {
            if (m_section == Section::None) failAt(where, kw + " outside a POINT_DATA or CELL_DATA section");
            readAttribute(kw);
        } else if (kw == "METADATA") {
            m_pos = m_tokStart;
            m_line = m_tokLine;
            skipMetadata();
        } else if (kw == "DIMENSIONS") {
            if (!structured) wrongDataset();
            geometryAfterData();
            if (m_dims) failAt(where, "a second DIMENSIONS line");
            m_dimsWhere = where;
            std::array<std::uint64_t, 3> d;
            std::uint64_t total = 1;
            for (int a = 0; a < 3; ++a) {
                d[a] = static_cast<std::uint64_t>(integer("DIMENSIONS", 1, std::numeric_limits<std::int32_t>::max()));
                total = product(total, d[a], "DIMENSIONS");
            }
            if (auto shortfall = pointMemoryShortfall(total))
                failAt(where, "DIMENSIONS describe " + std::to_string(total) + " points: " + *shortfall);
            if (total > std::numeric_limits<std::uint32_t>::max())
                failAt(where, "DIMENSIONS describe " + std::to_string(total) +
                                  " points, more than the 4294967295 points a volume can index");
            m_dims = d;
        } else if (kw == "ORIGIN" || kw == "SPACING" || kw == "ASPECT_RATIO") {
            if (m_dataset != Dataset::StructuredPoints) wrongDataset();
            glm::dvec3 v;
            for (int a = 0; a < 3; ++a) v[a] = number(kw);
            if (kw == "ORIGIN") {
                m_origin = v;
                m_originWhere = where;
            } else {
                m_spacing = v;
                m_spacingWhere = where;
            }
        } else if (kw == "POINTS") {
            if (m_dataset == Dataset::StructuredPoints || m_dataset == Dataset::RectilinearGrid) wrongDataset();
            geometryAfterData();
            readPoints();
        } else if (kw == "X_COORDINATES" || kw == "Y_COORDINATES" || kw == "Z_COORDINATES") {
            if (m_dataset != Dataset::RectilinearGrid) wrongDataset();
            geometryAfterData();
            readCoordinates(kw[0] - 'X');
        } else if (kw == "CELLS") {
            if (m_dataset != Dataset::UnstructuredGrid) wrongDataset();
            geometryAfterData();
            readCells(false, kw);
        } else if (kw == "CELL_TYPES") {
            if (m_dataset != Dataset::UnstructuredGrid) wrongDataset();
            geometryAfterData();
            readCellTypes();
        } else if (kw == "FACES" || kw == "FACE_OFFSETS" || kw == "POLYHEDRON_OFFSETS") {
            failAt(where, kw + ": a separate section of polyhedron faces is not supported; VTK's legacy writer "
                              "stores each polyhedron's faces in its CELLS entry (face count, then each face's "
                              "corner count and corners), which this reader reads");
        } else if (kw == "VERTICES" || kw == "LINES" || kw == "POLYGONS" || kw == "TRIANGLE_STRIPS") {
            if (m_dataset != Dataset::Polydata) wrongDataset();
            geometryAfterData();
            readCells(true, kw);
        } else {
            failAt(where, "unknown keyword " + quotedToken(*t) + " in a DATASET " + std::string(datasetName(m_dataset)));
        }
    }

    Volume volume;
    volume.sourcePath = m_file.path().string();
    volume.format = "legacy VTK " + m_version + " " + std::string(datasetName(m_dataset)) +
                    (m_binary ? " (BINARY)" : " (ASCII)");
    try {
        const std::vector<glm::dvec3> points = buildPoints();
        Cells cells;
        std::vector<std::uint64_t> kept; // file index of each kept cell
        bool storeCells = false;         // cells are volume cells of the file
        switch (m_dataset) {
        case Dataset::UnstructuredGrid:
            buildUnstructuredCells(points.size(), cells, kept);
            storeCells = true;
            break;
        case Dataset::Polydata:
            if (!m_polySections.empty()) {
                std::string list;
                for (const std::string& s : m_polySections) list += (list.empty() ? "" : ", ") + s;
                m_warnings.push_back("POLYDATA cells (" + list + ") ignored: only the points are read");
            }
            break;
        default: {
            const auto& d = *m_dims;
            const bool solid = d[0] > 1 && d[1] > 1 && d[2] > 1;
            const bool needCentres = m_pointArrays.empty() && !m_cellArrays.empty();
            if (solid || needCentres)
                cells = buildStructuredCells(m_dataset == Dataset::StructuredGrid ? CellType::Hexahedron
                                                                                  : CellType::Voxel);
            if (!solid) {
                const int extended = int(d[0] > 1) + int(d[1] > 1) + int(d[2] > 1);
                const int flat = extended == 2 ? (m_dataset == Dataset::StructuredGrid ? 9 : 8) : extended == 1 ? 3 : 1;
                m_skipped.add(CellTypeScheme::Vtk, flat, *knownCellCount());
            }
            storeCells = solid;
            std::uint64_t c = 0;
            kept.resize(cells.size());
            for (auto& k : kept) k = c++;
            break;
        }
        }
        volume.skippedCells = m_skipped;

        if (!m_pointArrays.empty() || m_cellArrays.empty() || m_dataset == Dataset::Polydata || cells.empty()) {
            volume.setPositions(points);
            for (const NamedArray& a : m_pointArrays) volume.addArray(a.name, a.components, a.values);
            if (!m_cellArrays.empty()) {
                std::string names;
                for (const NamedArray& a : m_cellArrays) names += (names.empty() ? "'" : ", '") + a.name + "'";
                m_warnings.push_back(
                    std::to_string(m_cellArrays.size()) + " cell array(s) ignored (" + names + "): " +
                    (m_pointArrays.empty() ? "the file has no volume cells to place them at"
                                           : "the file has point data, which is used instead"));
            }
            if (storeCells && m_options.keepCells) volume.cells = std::move(cells);
        } else {
            // Cell-centred data: one value per kept cell, placed at the cell's centre.
            std::vector<CellArray> arrays;
            for (const NamedArray& a : m_cellArrays) {
                CellArray c{a.name, a.components, {}};
                c.values.reserve(kept.size() * static_cast<std::size_t>(a.components));
                for (std::uint64_t k : kept)
                    for (int j = 0; j < a.components; ++j) c.values.push_back(a.values[k * a.components + j]);
                arrays.push_back(std::move(c));
            }
            convertCellDataToPoints(volume, points, cells, arrays);
            m_warnings.push_back("the file has only cell data: its " + std::to_string(kept.size()) +
                                 " cells are represented by their centres");
        }
        volume.warnings = std::move(m_warnings);
        volume.finalize();
    } catch (const IoError&) {
        throw;
    } catch (const Error& e) {
        throw IoError(m_file.path(), e.what());
    }
    return volume;
}

} // namespace

Volume readLegacyVtk(const FileBuffer& file, const ReadOptions& options) {
    LegacyVtkParser parser(file, options);
    return parser.parse();
}

} // namespace slabcast
