// SPDX-License-Identifier: BSD-3-Clause
// Gmsh MSH reader: version 4.1 (ASCII and binary, either byte order) and 2.x ASCII.
//
// What is read: $Nodes, $Elements (volume elements by their corner nodes; surface, line and point elements
// are counted in Volume::skippedCells), $NodeData (one field per name; of several time steps the last one is
// kept). $Entities is parsed (its binary form has no end marker we could search for safely) but not used;
// $PartitionedEntities, $PhysicalNames, $Periodic and any other $Foo ... $EndFoo are skipped; $ElementData and
// $ElementNodeData are skipped with a warning.
#include "data/memory_budget.h"
#include "io/text_scanner.h"
#include "io/volume_reader.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace slabcast {

namespace {

enum class ElementKind { Volume, Skipped, Unsupported, Unknown };

struct ElementInfo {
    ElementKind kind = ElementKind::Unknown;
    CellType type = CellType::Tetra;
    int nodes = 0;
    const char* what = ""; ///< for messages about unsupported types
};

/// Gmsh's element types (GmshDefines.h, MSH_*): what we do with each and how many nodes it lists. Higher-order
/// elements list their corner nodes first, in the linear element's order, so they are kept by those corners.
ElementInfo elementInfo(std::int64_t t) {
    auto vol = [](CellType c, int n) { return ElementInfo{ElementKind::Volume, c, n, ""}; };
    auto skip = [](int n) { return ElementInfo{ElementKind::Skipped, CellType::Tetra, n, ""}; };
    auto unsupported = [](const char* what) { return ElementInfo{ElementKind::Unsupported, CellType::Tetra, 0, what}; };
    using C = CellType;
    switch (t) {
    case 1: return skip(2);   // line
    case 2: return skip(3);   // triangle
    case 3: return skip(4);   // quadrangle
    case 4: return vol(C::Tetra, 4);
    case 5: return vol(C::Hexahedron, 8);
    case 6: return vol(C::Wedge, 6);
    case 7: return vol(C::Pyramid, 5);
    case 8: return skip(3);
    case 9: return skip(6);
    case 10: return skip(9);
    case 11: return vol(C::Tetra, 10);
    case 12: return vol(C::Hexahedron, 27);
    case 13: return vol(C::Wedge, 18);
    case 14: return vol(C::Pyramid, 14);
    case 15: return skip(1);  // point
    case 16: return skip(8);
    case 17: return vol(C::Hexahedron, 20);
    case 18: return vol(C::Wedge, 15);
    case 19: return vol(C::Pyramid, 13);
    case 20: return skip(9);
    case 21: return skip(10);
    case 22: return skip(12);
    case 23: case 24: return skip(15);
    case 25: return skip(21);
    case 26: return skip(4);
    case 27: return skip(5);
    case 28: return skip(6);
    case 29: return vol(C::Tetra, 20);
    case 30: return vol(C::Tetra, 35);
    case 31: return vol(C::Tetra, 56);
    case 32: return vol(C::Tetra, 22);
    case 33: return vol(C::Tetra, 28);
    case 34: return unsupported("polygon");
    case 35: return unsupported("polyhedron");
    case 36: return skip(16);
    case 37: return skip(25);
    case 38: return skip(36);
    case 39: return skip(12);
    case 40: return skip(16);
    case 41: return skip(20);
    case 42: return skip(28);
    case 43: return skip(36);
    case 44: return skip(45);
    case 45: return skip(55);
    case 46: return skip(66);
    case 47: return skip(49);
    case 48: return skip(64);
    case 49: return skip(81);
    case 50: return skip(100);
    case 51: return skip(121);
    case 52: return skip(18);
    case 53: return skip(21);
    case 54: return skip(24);
    case 55: return skip(27);
    case 56: return skip(30);
    case 57: return skip(24);
    case 58: return skip(28);
    case 59: return skip(32);
    case 60: return skip(36);
    case 61: return skip(40);
    case 62: case 63: case 64: case 65: case 66: return skip(static_cast<int>(t) - 55); // lines of 7..11 nodes
    case 67: return unsupported("Bezier line");
    case 68: return unsupported("Bezier triangle");
    case 69: return unsupported("Bezier polygon");
    case 70: return unsupported("C line");
    case 71: return vol(C::Tetra, 84);
    case 72: return vol(C::Tetra, 120);
    case 73: return vol(C::Tetra, 165);
    case 74: return vol(C::Tetra, 220);
    case 75: return vol(C::Tetra, 286);
    case 79: return vol(C::Tetra, 34);
    case 80: return vol(C::Tetra, 40);
    case 81: return vol(C::Tetra, 46);
    case 82: return vol(C::Tetra, 52);
    case 83: return vol(C::Tetra, 58);
    // Order-0 elements (one node, no corners): nothing to keep as a cell.
    case 84: case 85: case 86: case 87: case 88: case 89: case 132: return skip(1);
    case 90: return vol(C::Wedge, 40);
    case 91: return vol(C::Wedge, 75);
    case 92: return vol(C::Hexahedron, 64);
    case 93: return vol(C::Hexahedron, 125);
    case 94: return vol(C::Hexahedron, 216);
    case 95: return vol(C::Hexahedron, 343);
    case 96: return vol(C::Hexahedron, 512);
    case 97: return vol(C::Hexahedron, 729);
    case 98: return vol(C::Hexahedron, 1000);
    case 99: case 100: case 101: case 102: case 103: case 104: case 105: // incomplete hexahedra of order 3..9
        return vol(C::Hexahedron, 8 + 12 * (static_cast<int>(t) - 97));
    case 106: return vol(C::Wedge, 126);
    case 107: return vol(C::Wedge, 196);
    case 108: return vol(C::Wedge, 288);
    case 109: return vol(C::Wedge, 405);
    case 110: return vol(C::Wedge, 550);
    case 111: case 112: case 113: case 114: case 115: case 116: case 117: // incomplete prisms of order 3..9
        return vol(C::Wedge, 6 + 9 * (static_cast<int>(t) - 109));
    case 118: return vol(C::Pyramid, 30);
    case 119: return vol(C::Pyramid, 55);
    case 120: return vol(C::Pyramid, 91);
    case 121: return vol(C::Pyramid, 140);
    case 122: return vol(C::Pyramid, 204);
    case 123: return vol(C::Pyramid, 285);
    case 124: return vol(C::Pyramid, 385);
    case 125: case 126: case 127: case 128: case 129: case 130: case 131: // incomplete pyramids of order 3..9
        return vol(C::Pyramid, 5 + 8 * (static_cast<int>(t) - 123));
    case 133: case 134: case 135: case 136: return unsupported("sub-element");
    case 137: return vol(C::Tetra, 16);
    case 138: return skip(4); // triangle with a bubble node
    case 139: return vol(C::Tetra, 5);
    case 140: return skip(4); // trihedron (a flat transition element)
    default: return {};
    }
}

/// Node tags to point indices: a dense table for the usual compact tags, a hash map for the others.
class NodeIndex {
public:
    static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

    void reset(std::uint64_t denseLimit) {
        m_dense.assign(static_cast<std::size_t>(denseLimit), kNone);
        m_sparse.clear();
    }
    /// False when the tag is already present.
    bool insert(std::uint64_t tag, std::uint32_t index) {
        if (tag < m_dense.size()) {
            if (m_dense[tag] != kNone) return false;
            m_dense[tag] = index;
            return true;
        }
        return m_sparse.emplace(tag, index).second;
    }
    std::uint32_t find(std::uint64_t tag) const {
        if (tag < m_dense.size()) return m_dense[tag];
        const auto it = m_sparse.find(tag);
        return it == m_sparse.end() ? kNone : it->second;
    }

private:
    std::vector<std::uint32_t> m_dense;
    std::unordered_map<std::uint64_t, std::uint32_t> m_sparse;
};

struct NodeField {
    std::string name;
    int step = 0;
    double time = 0.0;
    int components = 1;
    std::vector<double> values; ///< pointCount * components, NaN where the file gives no value
    std::size_t droppedSteps = 0;
};

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

class MshParser {
public:
    MshParser(const FileBuffer& file, const ReadOptions& options)
        : m_file(file), m_options(options), m_text(file.text()), m_cursor(file) {}

    Volume parse();

private:
    // ---- tokens and values, in the file's encoding ----
    void skipSpace() {
        while (m_pos < m_text.size() && isSpace(m_text[m_pos])) {
            if (m_text[m_pos] == '\n') ++m_line;
            ++m_pos;
        }
    }
    std::optional<std::string_view> nextToken() {
        skipSpace();
        if (m_pos >= m_text.size()) return std::nullopt;
        m_tokenStart = m_pos;
        m_tokenLine = m_line;
        while (m_pos < m_text.size() && !isSpace(m_text[m_pos])) ++m_pos;
        return m_text.substr(m_tokenStart, m_pos - m_tokenStart);
    }
    std::string_view expectToken(std::string_view what) {
        auto token = nextToken();
        if (!token) failHere("expected " + std::string(what) + ", found the end of the file");
        return *token;
    }
    /// Error at the last token (ASCII: its line; binary files: its byte offset).
    [[noreturn]] void fail(const std::string& message) const {
        if (m_binary) throw IoError::atByte(m_file.path(), m_tokenStart, message);
        throw IoError::atLine(m_file.path(), m_tokenLine, message);
    }
    /// Error at the current position.
    [[noreturn]] void failHere(const std::string& message) const {
        if (m_binary) throw IoError::atByte(m_file.path(), m_pos, message);
        throw IoError::atLine(m_file.path(), m_line, message);
    }

    std::int64_t textInt(std::string_view what, std::int64_t lo, std::int64_t hi) {
        const auto token = expectToken(what);
        const auto value = TextScanner::parseInt(token);
        if (!value) fail("expected " + std::string(what) + " (an integer), found " + quotedToken(token));
        if (*value < lo || *value > hi)
            fail("expected " + std::string(what) + " in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                 "], found " + std::to_string(*value));
        return *value;
    }
    double textDouble(std::string_view what) {
        const auto token = expectToken(what);
        const auto value = TextScanner::parseDouble(token);
        if (!value) fail("expected " + std::string(what) + " (a number), found " + quotedToken(token));
        return *value;
    }
    /// A string tag: "quoted, possibly with spaces" or a bare word.
    std::string textString(std::string_view what) {
        skipSpace();
        if (m_pos < m_text.size() && m_text[m_pos] == '"') {
            m_tokenStart = m_pos;
            m_tokenLine = m_line;
            const std::size_t close = m_text.find('"', m_pos + 1);
            const std::size_t eol = m_text.find('\n', m_pos + 1);
            if (close == std::string_view::npos || close > eol)
                fail("expected " + std::string(what) + " to end with '\"' on the same line");
            std::string out(m_text.substr(m_pos + 1, close - m_pos - 1));
            m_pos = close + 1;
            return out;
        }
        return std::string(expectToken(what));
    }

    template <class T> T binary(std::string_view what) {
        m_tokenStart = m_pos;
        m_cursor.seek(m_pos);
        const T value = m_cursor.read<T>(what);
        m_pos = m_cursor.offset();
        return value;
    }
    /// A size_t of the writer (MSH 4.1 "data-size" bytes) or an ASCII count.
    std::uint64_t size(std::string_view what, std::uint64_t hi = std::numeric_limits<std::int64_t>::max()) {
        if (!m_binary) return static_cast<std::uint64_t>(textInt(what, 0, static_cast<std::int64_t>(hi)));
        const std::uint64_t value =
            m_sizeT == 8 ? binary<std::uint64_t>(what) : static_cast<std::uint64_t>(binary<std::uint32_t>(what));
        if (value > hi)
            fail("expected " + std::string(what) + " in [0, " + std::to_string(hi) + "], found " +
                 std::to_string(value));
        return value;
    }
    std::int64_t integer(std::string_view what, std::int64_t lo = std::numeric_limits<std::int32_t>::min(),
                         std::int64_t hi = std::numeric_limits<std::int32_t>::max()) {
        if (!m_binary) return textInt(what, lo, hi);
        const std::int64_t value = binary<std::int32_t>(what);
        if (value < lo || value > hi)
            fail("expected " + std::string(what) + " in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                 "], found " + std::to_string(value));
        return value;
    }
    double real(std::string_view what) { return m_binary ? binary<double>(what) : textDouble(what); }

    /// The $Nodes header's node count: refused when no memory holds its points (before the index limit, so that
    /// an absurd count says what it needs), or when it exceeds what a node index can hold.
    std::uint64_t nodeCount() {
        const std::uint64_t total = size("the number of nodes");
        if (auto shortfall = pointMemoryShortfall(total)) fail(std::to_string(total) + " nodes: " + *shortfall);
        if (total > NodeIndex::kNone - 1)
            fail("expected the number of nodes in [0, " + std::to_string(NodeIndex::kNone - 1) + "], found " +
                     std::to_string(total));
        return total;
    }

    /// Refuses a count from the file before anything is allocated for it: `count` items of at least `tokens`
    /// ASCII tokens (two bytes each with their separator) or `bytes` binary bytes must fit in what is left.
    void require(std::uint64_t count, std::uint64_t tokens, std::uint64_t bytes, std::string_view what) {
        const std::uint64_t left = m_text.size() - std::min(m_pos, m_text.size());
        const std::uint64_t per = m_binary ? bytes : 2 * tokens;
        if (per != 0 && count > (left + 1) / per)
            fail("the file claims " + std::to_string(count) + " " + std::string(what) + ", more than the " +
                 std::to_string(left) + " bytes left can hold");
    }

    /// After a text line that binary data follows: skip to just after its newline.
    void endLine() {
        while (m_pos < m_text.size() && m_text[m_pos] != '\n') ++m_pos;
        if (m_pos >= m_text.size()) failHere("expected binary data after this line, found the end of the file");
        ++m_pos;
        ++m_line;
    }
    void expectEnd(std::string_view section) {
        const std::string end = "$End" + std::string(section);
        const auto token = nextToken();
        if (!token) failHere("expected " + end + ", found the end of the file");
        if (*token != end) fail("expected " + end + ", found " + quotedToken(*token));
    }
    void skipSection(std::string_view name);

    // ---- sections ----
    void parseMeshFormat();
    void parseEntities();
    void parseNodes41();
    void parseNodes2();
    void parseElements41();
    void parseElements2();
    void parseNodeData();
    void addNode(std::uint64_t tag, const glm::dvec3& p);
    void readElement(std::int64_t type, const ElementInfo& info, std::uint64_t elementTag);
    std::uint32_t nodeIndex(std::uint64_t tag, std::uint64_t elementTag);

    const FileBuffer& m_file;
    const ReadOptions& m_options;
    std::string_view m_text;
    ByteCursor m_cursor;
    std::size_t m_pos = 0;
    std::uint64_t m_line = 1;
    std::size_t m_tokenStart = 0;
    std::uint64_t m_tokenLine = 1;

    bool m_binary = false;
    bool m_v2 = false;
    std::string m_versionText;
    int m_sizeT = 8;

    bool m_haveNodes = false;
    bool m_haveElements = false;
    std::vector<glm::dvec3> m_points;
    NodeIndex m_index;
    Cells m_cells;
    SkippedCells m_skipped;
    std::vector<NodeField> m_fields;
    std::size_t m_elementDataSections = 0;
    std::vector<std::string> m_warnings;
};

void MshParser::skipSection(std::string_view name) {
    const std::string end = "$End" + std::string(name);
    std::size_t at = m_pos;
    for (;;) {
        at = m_text.find(end, at);
        if (at == std::string_view::npos)
            fail("the $" + std::string(name) + " section has no " + end + " line");
        const bool startsLine = at == 0 || m_text[at - 1] == '\n' || m_text[at - 1] == '\r';
        const std::size_t after = at + end.size();
        const bool endsToken = after == m_text.size() || isSpace(m_text[after]);
        if (startsLine && endsToken) break;
        at = after;
    }
    m_line += static_cast<std::uint64_t>(std::count(m_text.begin() + static_cast<std::ptrdiff_t>(m_pos),
                                                    m_text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
    m_pos = at + end.size();
}

void MshParser::parseMeshFormat() {
    const auto first = nextToken();
    if (!first || *first != "$MeshFormat")
        fail("expected '$MeshFormat' at the start of a Gmsh file, found " + (first ? quotedToken(*first) : "nothing"));
    m_versionText = std::string(expectToken("the MSH version"));
    const auto version = TextScanner::parseDouble(m_versionText);
    if (!version) fail("expected the MSH version (a number such as 4.1), found " + quotedToken(m_versionText));
    const std::int64_t fileType = textInt("the file type (0: ASCII, 1: binary)", 0, 1);
    const std::int64_t dataSize = textInt("the data size", 0, 64);
    m_binary = fileType == 1;

    const double v = *version;
    if (v >= 2.0 && v < 3.0) {
        if (m_binary)
            fail("binary MSH " + m_versionText +
                 " files are not supported (ASCII 2.x and MSH 4.1 are); save the mesh from Gmsh as MSH 4.1");
        m_v2 = true;
    } else if (std::abs(v - 4.1) < 1e-9) {
        if (m_binary && dataSize != 4 && dataSize != 8)
            fail("expected a data size of 4 or 8 bytes (the writer's size_t), found " + std::to_string(dataSize));
        m_sizeT = m_binary ? static_cast<int>(dataSize) : 8;
    } else if (v >= 4.0 && v < 4.1) {
        fail("MSH " + m_versionText +
             " is not supported (its $Entities and $Nodes layouts differ from 4.1); save the mesh from Gmsh as "
             "MSH 4.1 (Mesh.MshFileVersion = 4.1)");
    } else {
        fail("MSH version " + m_versionText + " is not supported (supported: 4.1, and 2.x in ASCII)");
    }

    if (m_binary) {
        // The writer's int 1 tells the byte order.
        endLine();
        m_cursor.setOrder(std::endian::little);
        const auto one = binary<std::uint32_t>("the integer 1 that tells the byte order");
        if (one == byteSwapped(std::uint32_t{1})) {
            m_cursor.setOrder(std::endian::big);
        } else if (one != 1) {
            fail("expected the integer 1 (in either byte order) after '4.1 1 " + std::to_string(dataSize) +
                 "', found " + std::to_string(one));
        }
    }
    expectEnd("MeshFormat");
}

void MshParser::parseEntities() {
    const std::uint64_t counts[4] = {size("the number of point entities"), size("the number of curve entities"),
                                     size("the number of surface entities"), size("the number of volume entities")};
    for (int dim = 0; dim < 4; ++dim) {
        require(counts[dim], dim == 0 ? 5 : 8, dim == 0 ? 28 + m_sizeT : 52 + 2 * m_sizeT, "entities");
        for (std::uint64_t e = 0; e < counts[dim]; ++e) {
            (void)integer("an entity tag");
            for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) (void)real(dim == 0 ? "a point coordinate" : "a bounding box coordinate");
            const std::uint64_t physical = size("the number of physical tags");
            require(physical, 1, 4, "physical tags");
            for (std::uint64_t k = 0; k < physical; ++k) (void)integer("a physical tag");
            if (dim > 0) {
                const std::uint64_t bounding = size("the number of bounding entities");
                require(bounding, 1, 4, "bounding entity tags");
                for (std::uint64_t k = 0; k < bounding; ++k) (void)integer("a bounding entity tag");
            }
        }
    }
    expectEnd("Entities");
}

void MshParser::addNode(std::uint64_t tag, const glm::dvec3& p) {
    if (tag == 0) fail("node tag 0 is not allowed (Gmsh tags start at 1)");
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail("node tag " + std::to_string(tag) + " has a non-finite coordinate (" + std::to_string(p.x) + ", " +
             std::to_string(p.y) + ", " + std::to_string(p.z) + ")");
    if (!m_index.insert(tag, static_cast<std::uint32_t>(m_points.size())))
        fail("node tag " + std::to_string(tag) + " appears twice in $Nodes");
    m_points.push_back(p);
}

void MshParser::parseNodes41() {
    const std::uint64_t blocks = size("the number of node entity blocks");
    const std::uint64_t total = nodeCount();
    (void)size("the minimum node tag");
    const std::uint64_t maxTag = size("the maximum node tag");
    require(total, 4, static_cast<std::uint64_t>(m_sizeT) + 24, "nodes");
    require(blocks, 4, 12 + static_cast<std::uint64_t>(m_sizeT), "node entity blocks");
    // The dense table is sized by the header's maximum tag, but never beyond twice the node count
    // (which was checked against the file's size above); larger tags go to the hash map.
    m_index.reset(std::min<std::uint64_t>(maxTag, 2 * total + 1024) + 1);
    m_points.reserve(static_cast<std::size_t>(total));

    std::vector<std::uint64_t> tags;
    for (std::uint64_t b = 0; b < blocks; ++b) {
        const std::int64_t dim = integer("the entity dimension (0 to 3)", 0, 3);
        (void)integer("the entity tag");
        const bool parametric = integer("the parametric flag (0 or 1)", 0, 1) == 1;
        const std::uint64_t n = size("the number of nodes in the block");
        const int perNode = 3 + (parametric ? static_cast<int>(dim) : 0);
        require(n, 1 + static_cast<std::uint64_t>(perNode), static_cast<std::uint64_t>(m_sizeT + 8 * perNode),
                "nodes in the block");
        if (m_points.size() + n > total)
            fail("the node blocks list more nodes than the " + std::to_string(total) + " of the $Nodes header");
        tags.resize(static_cast<std::size_t>(n));
        for (auto& tag : tags) tag = size("a node tag");
        for (std::uint64_t tag : tags) {
            glm::dvec3 p;
            p.x = real("a node's x coordinate");
            const std::size_t nodeStart = m_tokenStart;
            const std::uint64_t nodeLine = m_tokenLine;
            p.y = real("a node's y coordinate");
            p.z = real("a node's z coordinate");
            for (int k = 3; k < perNode; ++k) (void)real("a node's parametric coordinate");
            m_tokenStart = nodeStart;
            m_tokenLine = nodeLine;
            addNode(tag, p);
        }
    }
    if (m_points.size() != total)
        failHere("the node blocks list " + std::to_string(m_points.size()) + " nodes, the $Nodes header " +
                 std::to_string(total));
    expectEnd("Nodes");
}

void MshParser::parseNodes2() {
    const std::uint64_t total = nodeCount();
    require(total, 4, 0, "nodes");
    m_index.reset(2 * total + 1024); // 2.x has no maximum tag; larger tags go to the hash map
    m_points.reserve(static_cast<std::size_t>(total));
    for (std::uint64_t i = 0; i < total; ++i) {
        const std::uint64_t tag = size("a node tag");
        const std::size_t nodeStart = m_tokenStart;
        const std::uint64_t nodeLine = m_tokenLine;
        glm::dvec3 p;
        p.x = real("a node's x coordinate");
        p.y = real("a node's y coordinate");
        p.z = real("a node's z coordinate");
        m_tokenStart = nodeStart;
        m_tokenLine = nodeLine;
        addNode(tag, p);
    }
    expectEnd("Nodes");
}

std::uint32_t MshParser::nodeIndex(std::uint64_t tag, std::uint64_t elementTag) {
    const std::uint32_t index = m_index.find(tag);
    if (index == NodeIndex::kNone)
        fail("element " + std::to_string(elementTag) + " refers to node tag " + std::to_string(tag) +
             ", which $Nodes does not define");
    return index;
}

void MshParser::readElement(std::int64_t type, const ElementInfo& info, std::uint64_t elementTag) {
    std::array<std::uint32_t, 8> corners{};
    const int keep = info.kind == ElementKind::Volume ? cornerCount(info.type) : 0;
    for (int k = 0; k < info.nodes; ++k) {
        const std::uint32_t index = nodeIndex(size("a node tag of an element"), elementTag);
        if (k < keep) corners[static_cast<std::size_t>(k)] = index;
    }
    if (info.kind != ElementKind::Volume) {
        m_skipped.add(CellTypeScheme::Gmsh, static_cast<int>(type));
        return;
    }
    if (info.type == CellType::Wedge) {
        // Gmsh's prism has its first triangle (0,1,2) turning counter-clockwise seen from the second one;
        // VTK's wedge turns it the other way (its (0,1,2) normal points away from (3,4,5)). Gmsh's own VTK
        // export maps a prism as 0,2,1,3,5,4; the corners of every prism order sit at the same places.
        std::swap(corners[1], corners[2]);
        std::swap(corners[4], corners[5]);
    }
    if (m_options.keepCells)
        m_cells.add(info.type, std::span<const std::uint32_t>(corners.data(), static_cast<std::size_t>(keep)));
}

void MshParser::parseElements41() {
    const std::uint64_t blocks = size("the number of element entity blocks");
    const std::uint64_t total = size("the number of elements");
    (void)size("the minimum element tag");
    (void)size("the maximum element tag");
    require(total, 2, 2 * static_cast<std::uint64_t>(m_sizeT), "elements");
    require(blocks, 4, 12 + static_cast<std::uint64_t>(m_sizeT), "element entity blocks");
    std::uint64_t seen = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
        (void)integer("the entity dimension (0 to 3)", 0, 3);
        (void)integer("the entity tag");
        const std::int64_t type = integer("the element type");
        const ElementInfo info = elementInfo(type);
        if (info.kind == ElementKind::Unknown) fail("unknown Gmsh element type " + std::to_string(type));
        if (info.kind == ElementKind::Unsupported)
            fail("Gmsh element type " + std::to_string(type) + " (" + info.what + ") is not supported");
        const std::uint64_t n = size("the number of elements in the block");
        const auto per = static_cast<std::uint64_t>(info.nodes) + 1;
        require(n, per, per * static_cast<std::uint64_t>(m_sizeT), "elements in the block");
        seen += n;
        if (seen > total)
            fail("the element blocks list more elements than the " + std::to_string(total) +
                 " of the $Elements header");
        for (std::uint64_t e = 0; e < n; ++e) readElement(type, info, size("an element tag"));
    }
    if (seen != total)
        failHere("the element blocks list " + std::to_string(seen) + " elements, the $Elements header " +
                 std::to_string(total));
    expectEnd("Elements");
}

void MshParser::parseElements2() {
    const std::uint64_t total = size("the number of elements");
    require(total, 4, 0, "elements");
    for (std::uint64_t e = 0; e < total; ++e) {
        const std::uint64_t tag = size("an element tag");
        const std::int64_t type = integer("the element type");
        const ElementInfo info = elementInfo(type);
        if (info.kind == ElementKind::Unknown) fail("unknown Gmsh element type " + std::to_string(type));
        if (info.kind == ElementKind::Unsupported)
            fail("Gmsh element type " + std::to_string(type) + " (" + info.what + ") is not supported");
        const std::uint64_t tagCount = size("the number of element tags", 1000);
        for (std::uint64_t k = 0; k < tagCount; ++k) (void)integer("an element tag (physical, elementary, ...)");
        readElement(type, info, tag);
    }
    expectEnd("Elements");
}

void MshParser::parseNodeData() {
    if (!m_haveNodes) fail("$NodeData before $Nodes: its node tags cannot be resolved");
    // The header is ASCII even in binary files.
    const std::int64_t strings = textInt("the number of string tags", 0, 1000);
    std::string name;
    for (std::int64_t k = 0; k < strings; ++k) {
        std::string s = textString("a string tag");
        if (k == 0) name = std::move(s);
    }
    const std::int64_t reals = textInt("the number of real tags", 0, 1000);
    double time = 0.0;
    for (std::int64_t k = 0; k < reals; ++k) {
        const double t = textDouble("a real tag (the time)");
        if (k == 0) time = t;
    }
    const std::int64_t ints = textInt("the number of integer tags", 3, 1000);
    const auto step = static_cast<int>(textInt("the time step", 0, std::numeric_limits<std::int32_t>::max()));
    const auto components = static_cast<int>(textInt("the number of components", 1, 64));
    const std::uint64_t entries = static_cast<std::uint64_t>(textInt("the number of entries", 0, std::numeric_limits<std::int64_t>::max()));
    for (std::int64_t k = 3; k < ints; ++k) (void)textInt("an integer tag", std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
    if (name.empty()) name = "NodeData" + std::to_string(m_fields.size() + 1);
    if (m_binary) endLine();
    require(entries, 1 + static_cast<std::uint64_t>(components), 4 + 8 * static_cast<std::uint64_t>(components),
            "node data entries");

    auto it = std::find_if(m_fields.begin(), m_fields.end(), [&](const NodeField& f) { return f.name == name; });
    NodeField* field = it == m_fields.end() ? nullptr : &*it;
    bool keep = true;
    if (!field) {
        m_fields.push_back({name, step, time, components, {}, 0});
        field = &m_fields.back();
    } else if (step > field->step) {
        ++field->droppedSteps;
        field->step = step;
        field->time = time;
        field->components = components;
        field->values.clear();
    } else if (step < field->step) {
        ++field->droppedSteps;
        keep = false;
    } else if (components != field->components) {
        fail("$NodeData '" + name + "' step " + std::to_string(step) + " has " + std::to_string(components) +
             " components here and " + std::to_string(field->components) + " in an earlier section");
    }
    if (keep && field->values.empty())
        field->values.assign(m_points.size() * static_cast<std::size_t>(components),
                             std::numeric_limits<double>::quiet_NaN());

    for (std::uint64_t e = 0; e < entries; ++e) {
        const std::uint64_t tag = m_binary ? static_cast<std::uint64_t>(binary<std::int32_t>("a node tag"))
                                           : size("a node tag");
        const std::uint32_t index = m_index.find(tag);
        if (index == NodeIndex::kNone)
            fail("$NodeData '" + name + "' gives a value for node tag " + std::to_string(tag) +
                 ", which $Nodes does not define");
        for (int c = 0; c < components; ++c) {
            const double value = real("a node data value");
            if (keep) field->values[static_cast<std::size_t>(index) * static_cast<std::size_t>(components) +
                                    static_cast<std::size_t>(c)] = value;
        }
    }
    expectEnd("NodeData");
}

Volume MshParser::parse() {
    parseMeshFormat();
    while (auto token = nextToken()) {
        if (!token->starts_with("$") || token->size() < 2)
            fail("expected a section such as $Nodes or $Elements, found " + quotedToken(*token));
        const std::string name(token->substr(1));
        if (name.starts_with("End")) fail("unexpected " + quotedToken(*token) + " without its opening section");
        if (name == "Nodes") {
            if (m_haveNodes) fail("a second $Nodes section is not supported");
            m_haveNodes = true;
            if (m_binary) endLine();
            m_v2 ? parseNodes2() : parseNodes41();
        } else if (name == "Elements") {
            if (!m_haveNodes) fail("$Elements before $Nodes: its node tags cannot be resolved");
            if (m_haveElements) fail("a second $Elements section is not supported");
            m_haveElements = true;
            if (m_binary) endLine();
            m_v2 ? parseElements2() : parseElements41();
        } else if (name == "Entities" && !m_v2) {
            if (m_binary) endLine();
            parseEntities();
        } else if (name == "NodeData") {
            parseNodeData();
        } else if (name == "ElementData" || name == "ElementNodeData") {
            ++m_elementDataSections;
            skipSection(name);
        } else if (name == "MeshFormat") {
            fail("a second $MeshFormat section");
        } else {
            // $PhysicalNames, $PartitionedEntities, $Periodic, $GhostElements, $Parametrizations, comments...
            skipSection(name);
        }
    }
    if (!m_haveNodes) failHere("the file has no $Nodes section");

    Volume volume;
    volume.sourcePath = m_file.path().string();
    volume.format = "Gmsh MSH " + m_versionText +
                    (m_binary ? (m_cursor.order() == std::endian::big ? " (binary, big-endian)" : " (binary, little-endian)")
                              : " (ASCII)");
    volume.setPositions(m_points);
    volume.cells = std::move(m_cells);
    volume.skippedCells = m_skipped;
    for (const NodeField& f : m_fields) {
        const std::size_t missing = static_cast<std::size_t>(
            std::count_if(f.values.begin(), f.values.end(), [](double v) { return std::isnan(v); }));
        volume.addArray(f.name, f.components, f.values);
        if (f.droppedSteps > 0)
            m_warnings.push_back("field '" + f.name + "': kept the last time step (step " + std::to_string(f.step) +
                                 ", time " + std::to_string(f.time) + "), dropped " + std::to_string(f.droppedSteps) +
                                 " other time step(s)");
        if (missing > 0)
            m_warnings.push_back("field '" + f.name + "': " + std::to_string(missing / static_cast<std::size_t>(f.components)) +
                                 " of " + std::to_string(m_points.size()) + " nodes have no value (NaN)");
    }
    if (m_elementDataSections > 0)
        m_warnings.push_back(std::to_string(m_elementDataSections) +
                             " $ElementData/$ElementNodeData section(s) skipped: only $NodeData is read");
    volume.warnings = std::move(m_warnings);
    volume.finalize();
    return volume;
}

} // namespace

/// Reads a Gmsh MSH 4.1 (ASCII or binary) or 2.x ASCII mesh: all nodes as points, volume elements as cells by
/// their corners in VTK's order, $NodeData as fields (the last time step of each name). Throws IoError naming
/// the file and the line (ASCII) or byte offset (binary) for anything it cannot read.
Volume readGmsh(const FileBuffer& file, const ReadOptions& options) {
    try {
        MshParser parser(file, options);
        return parser.parse();
    } catch (const IoError&) {
        throw;
    } catch (const Error& e) {
        throw IoError(file.path(), e.what());
    } catch (const std::bad_alloc&) {
        throw IoError(file.path(), "not enough memory to read this Gmsh file");
    }
}

} // namespace slabcast
