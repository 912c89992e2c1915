// SPDX-License-Identifier: BSD-3-Clause
// Enzo AMR reader: the `.hierarchy` text (or the parameter file beside it) and the HDF5 files it names.
//
// Each grid's cell-centred fields are read with HDF5's C API; the result is a point cloud with one point per
// leaf cell (a cell whose centre no child grid covers), at the cell centre, with every 3D floating-point field
// the grids have. Fields that the parameter file gives a `#DataCGSConversionFactor` for (Density, the
// velocities) are converted to CGS units, as VTK's Enzo reader does.
#include "io/text_scanner.h"
#include "io/volume_reader.h"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

namespace slabcast {

namespace {

constexpr std::int64_t kMaxDimension = std::int64_t{1} << 20; ///< cells along one axis of one grid
constexpr std::int64_t kMaxGhostZones = 32;                   ///< Enzo uses 3 to 5 on each side
constexpr std::int64_t kMaxCells = std::int64_t{1} << 31;      ///< active cells of all grids together

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}

std::string_view leadingText(const FileBuffer& file, std::size_t bytes) {
    std::string_view t = file.text().substr(0, bytes);
    while (!t.empty() && (t.front() == ' ' || t.front() == '\t' || t.front() == '\r' || t.front() == '\n'))
        t.remove_prefix(1);
    return t;
}

/// The hierarchy text starts with "Grid = 1" and names the grid's rank and dimensions right after.
bool looksLikeHierarchyText(const FileBuffer& file) {
    const std::string_view t = leadingText(file, 1024);
    if (t.find('\0') != std::string_view::npos) return false;
    const auto eol = t.find('\n');
    if (eol == std::string_view::npos) return false;
    std::string_view first = trim(t.substr(0, eol));
    if (!first.starts_with("Grid")) return false;
    first = trim(first.substr(4));
    if (!first.starts_with("=")) return false;
    if (trim(first.substr(1)) != "1") return false;
    return t.find("GridRank") != std::string_view::npos || t.find("GridDimension") != std::string_view::npos;
}

std::filesystem::path siblingHierarchy(const std::filesystem::path& parameterFile) {
    std::filesystem::path p = parameterFile;
    p += ".hierarchy";
    return p;
}

// ---- HDF5 helpers ----

/// Owns an HDF5 identifier.
class H5Id {
public:
    H5Id() = default;
    H5Id(hid_t id, herr_t (*close)(hid_t)) : m_id(id), m_close(close) {}
    H5Id(const H5Id&) = delete;
    H5Id& operator=(const H5Id&) = delete;
    H5Id(H5Id&& other) noexcept : m_id(other.m_id), m_close(other.m_close) { other.m_id = -1; }
    H5Id& operator=(H5Id&& other) noexcept {
        std::swap(m_id, other.m_id);
        std::swap(m_close, other.m_close);
        return *this;
    }
    ~H5Id() {
        if (m_id >= 0 && m_close) m_close(m_id);
    }
    hid_t get() const { return m_id; }
    bool valid() const { return m_id >= 0; }

private:
    hid_t m_id = -1;
    herr_t (*m_close)(hid_t) = nullptr;
};

/// HDF5's library is not thread-safe in its usual build, and its automatic error printing is global: both are
/// handled here for the duration of one read.
class Hdf5Session {
public:
    Hdf5Session() : m_lock(mutex()) {
        H5Eget_auto2(H5E_DEFAULT, &m_func, &m_data);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    ~Hdf5Session() { H5Eset_auto2(H5E_DEFAULT, m_func, m_data); }
    Hdf5Session(const Hdf5Session&) = delete;
    Hdf5Session& operator=(const Hdf5Session&) = delete;

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    std::lock_guard<std::mutex> m_lock;
    H5E_auto2_t m_func = nullptr;
    void* m_data = nullptr;
};

herr_t collectHdf5Error(unsigned, const H5E_error2_t* error, void* data) {
    auto* out = static_cast<std::vector<std::string>*>(data);
    if (error && error->desc && *error->desc) out->emplace_back(error->desc);
    return 0;
}

/// HDF5's reason for the last failure (the outermost and the innermost message of its stack), and clears the
/// stack.
std::string hdf5Reason() {
    std::vector<std::string> stack;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, &collectHdf5Error, &stack);
    H5Eclear2(H5E_DEFAULT);
    if (stack.empty()) return "HDF5 gave no reason";
    if (stack.size() == 1) return "HDF5: " + stack.front();
    return "HDF5: " + stack.front() + ": " + stack.back();
}

std::string number(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.10g", v);
    return buffer;
}

// ---- the hierarchy ----

struct EnzoGrid {
    int id = 0;
    std::uint64_t line = 0; ///< of "Grid = N"
    std::array<std::int64_t, 3> dims{}, start{}, end{};
    std::array<double, 3> left{}, right{};
    std::array<std::uint64_t, 6> lines{}; ///< of dims, start, end, left, right, rank; 0: missing
    std::string baryonFile;
    std::uint64_t baryonLine = 0;
    int baryonFields = -1;
    int nextThisLevel = -1; ///< -1: no pointer line; 0: none
    int nextNextLevel = -1;
    int level = -1;
    std::vector<int> children;

    std::array<std::int64_t, 3> active() const { return {end[0] - start[0] + 1, end[1] - start[1] + 1, end[2] - start[2] + 1}; }
    std::int64_t activeCells() const {
        const auto a = active();
        return a[0] * a[1] * a[2];
    }
    double width(int axis) const { return (right[axis] - left[axis]) / static_cast<double>(active()[axis]); }
};

class HierarchyParser {
public:
    explicit HierarchyParser(const FileBuffer& file) : m_file(file) {}
    std::vector<EnzoGrid> parse();
    bool hadPointers() const { return m_pointers; }

private:
    [[noreturn]] void fail(std::uint64_t line, const std::string& message) const {
        throw IoError::atLine(m_file.path(), line, message);
    }
    void parseLine(std::string_view line, std::uint64_t number);
    void parsePointer(std::string_view line, std::uint64_t number);
    template <class T, std::size_t N>
    void parseValues(std::string_view value, std::uint64_t number, std::string_view key, std::array<T, N>& out);
    void validate(EnzoGrid& grid, std::int64_t& totalCells) const;

    const FileBuffer& m_file;
    std::vector<EnzoGrid> m_grids;
    bool m_pointers = false;
};

template <class T, std::size_t N>
void HierarchyParser::parseValues(std::string_view value, std::uint64_t number, std::string_view key,
                                  std::array<T, N>& out) {
    TextScanner scanner(m_file.path(), value, 0, number);
    std::size_t count = 0;
    while (auto token = scanner.next()) {
        if (count == N)
            fail(number, "expected " + std::to_string(N) + " values for " + std::string(key) + ", found more");
        if constexpr (std::is_integral_v<T>) {
            const auto v = TextScanner::parseInt(*token);
            if (!v) fail(number, "expected integers for " + std::string(key) + ", found '" + std::string(*token) + "'");
            out[count] = *v;
        } else {
            const auto v = TextScanner::parseDouble(*token);
            if (!v || !std::isfinite(*v))
                fail(number, "expected finite numbers for " + std::string(key) + ", found '" + std::string(*token) + "'");
            out[count] = *v;
        }
        ++count;
    }
    if (count != N)
        fail(number, "expected " + std::to_string(N) + " values for " + std::string(key) + ", found " +
                         std::to_string(count));
}

void HierarchyParser::parsePointer(std::string_view line, std::uint64_t number) {
    // "Pointer: Grid[3]->NextGridNextLevel = 5"
    auto bad = [&]() {
        fail(number, "expected 'Pointer: Grid[N]->NextGridThisLevel = M' or '...->NextGridNextLevel = M', found '" +
                         std::string(line.substr(0, 80)) + "'");
    };
    std::string_view rest = trim(line.substr(std::string_view("Pointer:").size()));
    if (!rest.starts_with("Grid[")) bad();
    rest.remove_prefix(5);
    const auto close = rest.find(']');
    if (close == std::string_view::npos) bad();
    const auto from = TextScanner::parseInt(rest.substr(0, close));
    rest.remove_prefix(close + 1);
    if (!rest.starts_with("->")) bad();
    rest.remove_prefix(2);
    const auto eq = rest.find('=');
    if (!from || eq == std::string_view::npos) bad();
    const std::string_view which = trim(rest.substr(0, eq));
    const auto to = TextScanner::parseInt(trim(rest.substr(eq + 1)));
    if (!to) bad();
    if (*from < 1 || *from > static_cast<std::int64_t>(m_grids.size()))
        fail(number, "the pointer names grid " + std::to_string(*from) + ", which has not been defined above");
    if (*to < 0 || *to > std::numeric_limits<int>::max())
        fail(number, "the pointer names grid " + std::to_string(*to) + ", which cannot exist");
    EnzoGrid& g = m_grids[static_cast<std::size_t>(*from - 1)];
    if (which == "NextGridThisLevel") g.nextThisLevel = static_cast<int>(*to);
    else if (which == "NextGridNextLevel") g.nextNextLevel = static_cast<int>(*to);
    else bad();
    m_pointers = true;
}

void HierarchyParser::parseLine(std::string_view line, std::uint64_t number) {
    line = trim(line);
    if (line.empty() || line.front() == '#') return;
    if (line.starts_with("Pointer:")) return parsePointer(line, number);
    const auto eq = line.find('=');
    if (eq == std::string_view::npos)
        fail(number, "expected 'Key = value', found '" + std::string(line.substr(0, 80)) + "'");
    const std::string_view key = trim(line.substr(0, eq));
    const std::string_view value = trim(line.substr(eq + 1));
    if (key == "Grid") {
        const auto id = TextScanner::parseInt(value);
        const auto expected = static_cast<std::int64_t>(m_grids.size()) + 1;
        if (!id || *id != expected)
            fail(number, "expected 'Grid = " + std::to_string(expected) + "' (grids are numbered in order), found 'Grid = " +
                             std::string(value.substr(0, 20)) + "'");
        EnzoGrid g;
        g.id = static_cast<int>(expected);
        g.line = number;
        m_grids.push_back(std::move(g));
        return;
    }
    if (m_grids.empty()) fail(number, "expected 'Grid = 1' before '" + std::string(key) + "'");
    EnzoGrid& g = m_grids.back();
    if (key == "GridRank") {
        const auto rank = TextScanner::parseInt(value);
        if (!rank || *rank < 1 || *rank > 3) fail(number, "expected GridRank 1, 2 or 3, found '" + std::string(value) + "'");
        if (*rank != 3)
            fail(number, "grid " + std::to_string(g.id) + " has GridRank " + std::to_string(*rank) +
                             ": only 3D Enzo data is supported");
        g.lines[5] = number;
    } else if (key == "GridDimension") {
        parseValues(value, number, key, g.dims);
        g.lines[0] = number;
    } else if (key == "GridStartIndex") {
        parseValues(value, number, key, g.start);
        g.lines[1] = number;
    } else if (key == "GridEndIndex") {
        parseValues(value, number, key, g.end);
        g.lines[2] = number;
    } else if (key == "GridLeftEdge") {
        parseValues(value, number, key, g.left);
        g.lines[3] = number;
    } else if (key == "GridRightEdge") {
        parseValues(value, number, key, g.right);
        g.lines[4] = number;
    } else if (key == "BaryonFileName") {
        if (value.empty()) fail(number, "expected a file name after 'BaryonFileName ='");
        g.baryonFile = std::string(value);
        g.baryonLine = number;
    } else if (key == "NumberOfBaryonFields") {
        const auto n = TextScanner::parseInt(value);
        if (!n || *n < 0 || *n > 1000) fail(number, "expected NumberOfBaryonFields in [0, 1000], found '" + std::string(value) + "'");
        g.baryonFields = static_cast<int>(*n);
    }
}

void HierarchyParser::validate(EnzoGrid& g, std::int64_t& totalCells) const {
    static const char* const kKeys[6] = {"GridDimension", "GridStartIndex", "GridEndIndex",
                                         "GridLeftEdge",  "GridRightEdge",  "GridRank"};
    for (int k = 0; k < 6; ++k)
        if (g.lines[static_cast<std::size_t>(k)] == 0)
            fail(g.line, "grid " + std::to_string(g.id) + " has no " + kKeys[k] + " line (is the hierarchy truncated?)");
    for (std::size_t a = 0; a < 3; ++a) {
        const std::string axis = std::string(1, "xyz"[a]);
        if (g.dims[a] < 1 || g.dims[a] > kMaxDimension)
            fail(g.lines[0], "grid " + std::to_string(g.id) + ": GridDimension " + std::to_string(g.dims[a]) + " along " +
                             axis + " is outside [1, " + std::to_string(kMaxDimension) + "]");
        if (g.start[a] < 0 || g.start[a] > kMaxGhostZones || g.end[a] < g.start[a] || g.end[a] >= g.dims[a] ||
            g.dims[a] - 1 - g.end[a] > kMaxGhostZones)
            fail(std::max(g.lines[1], g.lines[2]), "grid " + std::to_string(g.id) + ": GridStartIndex " + std::to_string(g.start[a]) +
                             " and GridEndIndex " + std::to_string(g.end[a]) + " along " + axis +
                             " do not describe an active zone inside GridDimension " + std::to_string(g.dims[a]) +
                             " with at most " + std::to_string(kMaxGhostZones) + " ghost zones on each side");
        if (!(g.right[a] > g.left[a]))
            fail(std::max(g.lines[3], g.lines[4]), "grid " + std::to_string(g.id) + ": GridRightEdge " + number(g.right[a]) +
                             " is not beyond GridLeftEdge " + number(g.left[a]) + " along " + axis);
    }
    const auto a = g.active();
    if (a[0] * a[1] > kMaxCells / a[2] || g.activeCells() > kMaxCells - totalCells)
        fail(std::max(g.lines[1], g.lines[2]), "grid " + std::to_string(g.id) + "'s active zone of " + std::to_string(a[0]) + " x " +
                         std::to_string(a[1]) + " x " + std::to_string(a[2]) +
                         " cells takes the data set beyond the 2^31 cells Slabcast reads");
    totalCells += g.activeCells();
}

std::vector<EnzoGrid> HierarchyParser::parse() {
    const std::string_view text = m_file.text();
    if (text.find('\0') != std::string_view::npos)
        throw IoError::atByte(m_file.path(), text.find('\0'), "a NUL byte in the hierarchy text");
    std::size_t pos = 0;
    std::uint64_t number = 1;
    while (pos < text.size()) {
        std::size_t eol = text.find('\n', pos);
        if (eol == std::string_view::npos) eol = text.size();
        parseLine(text.substr(pos, eol - pos), number);
        pos = eol + 1;
        ++number;
    }
    if (m_grids.empty()) fail(1, "expected 'Grid = 1': the hierarchy lists no grids");
    std::int64_t totalCells = 0;
    for (EnzoGrid& g : m_grids) validate(g, totalCells);

    const auto count = static_cast<int>(m_grids.size());
    auto grid = [&](int id) -> EnzoGrid& { return m_grids[static_cast<std::size_t>(id - 1)]; };
    if (m_pointers) {
        for (const EnzoGrid& g : m_grids) {
            if (g.nextThisLevel < 0 || g.nextNextLevel < 0)
                fail(g.line, "grid " + std::to_string(g.id) + " has no " +
                                 (g.nextThisLevel < 0 ? "NextGridThisLevel" : "NextGridNextLevel") +
                                 " pointer line (is the hierarchy truncated?)");
            if (g.nextThisLevel > count || g.nextNextLevel > count)
                fail(g.line, "grid " + std::to_string(g.id) + " points to grid " +
                                 std::to_string(std::max(g.nextThisLevel, g.nextNextLevel)) + ", but the hierarchy lists " +
                                 std::to_string(count) + " grids (is it truncated?)");
        }
        // Level 0: grid 1 and its NextGridThisLevel chain. A grid's children: its NextGridNextLevel and that
        // grid's NextGridThisLevel chain.
        std::vector<int> frontier;
        for (int id = 1; id != 0 && grid(id).level < 0; id = grid(id).nextThisLevel) {
            grid(id).level = 0;
            frontier.push_back(id);
        }
        while (!frontier.empty()) {
            std::vector<int> next;
            for (int parent : frontier) {
                const int level = grid(parent).level + 1;
                for (int c = grid(parent).nextNextLevel; c != 0; c = grid(c).nextThisLevel) {
                    EnzoGrid& child = grid(c);
                    if (child.level >= 0 && child.level != level)
                        fail(child.line, "grid " + std::to_string(c) + " is reached at levels " +
                                             std::to_string(child.level) + " and " + std::to_string(level) +
                                             " through the hierarchy's pointers");
                    if (std::find(grid(parent).children.begin(), grid(parent).children.end(), c) !=
                        grid(parent).children.end())
                        fail(child.line, "the pointers from grid " + std::to_string(parent) + " form a loop");
                    grid(parent).children.push_back(c);
                    if (child.level < 0) {
                        child.level = level;
                        next.push_back(c);
                    }
                }
            }
            frontier = std::move(next);
        }
        for (const EnzoGrid& g : m_grids)
            if (g.level < 0)
                fail(g.line, "grid " + std::to_string(g.id) + " is not reachable from grid 1 through the pointers");
    } else {
        // No pointer lines: levels from the cell widths, children are the next level's grids inside a grid.
        std::vector<double> widths;
        for (const EnzoGrid& g : m_grids) widths.push_back(g.width(0));
        std::sort(widths.begin(), widths.end(), std::greater<>());
        std::vector<double> distinct;
        for (double w : widths)
            if (distinct.empty() || w < distinct.back() * (1.0 - 1e-6)) distinct.push_back(w);
        for (EnzoGrid& g : m_grids) {
            const double w = g.width(0);
            g.level = static_cast<int>(std::find_if(distinct.begin(), distinct.end(),
                                                    [&](double d) { return std::abs(d - w) <= d * 1e-6; }) -
                                       distinct.begin());
        }
        for (EnzoGrid& p : m_grids)
            for (const EnzoGrid& c : m_grids)
                if (c.level == p.level + 1) p.children.push_back(c.id);
    }
    return std::move(m_grids);
}

/// `#DataCGSConversionFactor[i]` of the parameter file, by the name `DataLabel[i]` gives.
std::map<std::string, double> readConversionFactors(const FileBuffer& file) {
    std::map<int, std::string> labels;
    std::map<int, std::pair<double, std::uint64_t>> factors;
    const std::string_view text = file.text();
    std::size_t pos = 0;
    std::uint64_t number = 1;
    auto index = [&](std::string_view key, std::string_view prefix) -> std::optional<int> {
        if (!key.starts_with(prefix)) return std::nullopt;
        key.remove_prefix(prefix.size());
        if (key.size() < 3 || key.front() != '[' || key.back() != ']') return std::nullopt;
        const auto i = TextScanner::parseInt(key.substr(1, key.size() - 2));
        if (!i || *i < 0 || *i > 100000) return std::nullopt;
        return static_cast<int>(*i);
    };
    while (pos < text.size()) {
        std::size_t eol = text.find('\n', pos);
        if (eol == std::string_view::npos) eol = text.size();
        const std::string_view line = trim(text.substr(pos, eol - pos));
        const auto eq = line.find('=');
        if (eq != std::string_view::npos) {
            const std::string_view key = trim(line.substr(0, eq));
            const std::string_view value = trim(line.substr(eq + 1));
            if (auto i = index(key, "DataLabel")) {
                labels[*i] = std::string(value);
            } else if (auto j = index(key, "#DataCGSConversionFactor")) {
                const auto f = TextScanner::parseDouble(value);
                if (!f || !std::isfinite(*f))
                    throw IoError::atLine(file.path(), number,
                                          "expected a number after '" + std::string(key) + " =', found '" +
                                              std::string(value.substr(0, 40)) + "'");
                factors[*j] = {*f, number};
            }
        }
        pos = eol + 1;
        ++number;
    }
    std::map<std::string, double> out;
    for (const auto& [i, f] : factors) {
        const auto it = labels.find(i);
        if (it != labels.end()) out[it->second] = f.first;
    }
    return out;
}

struct FieldColumn {
    std::string name;
    std::vector<float> values; ///< one per point emitted so far
};

class EnzoReader {
public:
    EnzoReader(const FileBuffer& hierarchy, std::optional<FileBuffer> parameters)
        : m_hierarchy(hierarchy), m_parameters(std::move(parameters)) {}
    Volume read();

private:
    std::filesystem::path resolveDataFile(const EnzoGrid& g) const;
    hid_t openFile(const EnzoGrid& g);
    void readGrid(const EnzoGrid& g, const std::vector<char>& covered);

    // First member: destroyed last, so the HDF5 files below close while HDF5 is still locked and silenced.
    Hdf5Session m_session;
    const FileBuffer& m_hierarchy;
    std::optional<FileBuffer> m_parameters;
    std::map<std::string, double> m_factors;
    std::map<std::string, H5Id> m_files;
    std::vector<glm::dvec3> m_points;
    std::vector<FieldColumn> m_fields;
    std::map<std::string, std::size_t> m_gridsWithoutField;
    std::vector<std::string> m_warnings;
};

std::filesystem::path EnzoReader::resolveDataFile(const EnzoGrid& g) const {
    // The hierarchy names the files where the simulation wrote them; look beside the hierarchy first.
    const std::filesystem::path dir = m_hierarchy.path().parent_path();
    const std::filesystem::path named(g.baryonFile);
    std::vector<std::filesystem::path> candidates{dir / named.filename()};
    if (named.is_absolute()) candidates.push_back(named);
    else candidates.push_back(dir / named);
    std::error_code ec;
    for (const auto& c : candidates)
        if (std::filesystem::is_regular_file(c, ec)) return c;
    throw IoError::atLine(m_hierarchy.path(), g.baryonLine,
                          "grid " + std::to_string(g.id) + "'s HDF5 file '" + g.baryonFile + "' was not found (looked for " +
                              candidates[0].string() + " and " + candidates[1].string() + ")");
}

hid_t EnzoReader::openFile(const EnzoGrid& g) {
    const std::filesystem::path path = resolveDataFile(g);
    auto it = m_files.find(path.string());
    if (it != m_files.end()) return it->second.get();
    H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), &H5Fclose);
    if (!file.valid())
        throw IoError::atLine(m_hierarchy.path(), g.baryonLine,
                              "cannot open grid " + std::to_string(g.id) + "'s HDF5 file " + path.string() + ": " +
                                  hdf5Reason());
    const hid_t id = file.get();
    m_files.emplace(path.string(), std::move(file));
    return id;
}

void EnzoReader::readGrid(const EnzoGrid& g, const std::vector<char>& covered) {
    const auto active = g.active();
    const std::size_t firstPoint = m_points.size();
    std::size_t leaves = 0;
    for (std::int64_t k = 0; k < active[2]; ++k)
        for (std::int64_t j = 0; j < active[1]; ++j)
            for (std::int64_t i = 0; i < active[0]; ++i) {
                const auto flat = static_cast<std::size_t>((k * active[1] + j) * active[0] + i);
                if (covered[flat]) continue;
                m_points.push_back({g.left[0] + (static_cast<double>(i) + 0.5) * g.width(0),
                                    g.left[1] + (static_cast<double>(j) + 0.5) * g.width(1),
                                    g.left[2] + (static_cast<double>(k) + 0.5) * g.width(2)});
                ++leaves;
            }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<bool> given(m_fields.size(), false);
    auto column = [&](const std::string& name) -> FieldColumn& {
        for (std::size_t f = 0; f < m_fields.size(); ++f)
            if (m_fields[f].name == name) {
                given[f] = true;
                return m_fields[f];
            }
        // A field no earlier grid had: NaN for the earlier points.
        m_fields.push_back({name, std::vector<float>(firstPoint, nan)});
        m_gridsWithoutField[name] = static_cast<std::size_t>(g.id - 1);
        given.push_back(true);
        return m_fields.back();
    };

    if (g.baryonFile.empty()) {
        if (g.baryonFields > 0)
            throw IoError::atLine(m_hierarchy.path(), g.line,
                                  "grid " + std::to_string(g.id) + " has " + std::to_string(g.baryonFields) +
                                      " baryon fields but no BaryonFileName line");
    } else if (leaves > 0) {
        const hid_t file = openFile(g);
        const std::filesystem::path path = resolveDataFile(g);
        char groupName[32];
        std::snprintf(groupName, sizeof groupName, "/Grid%08d", g.id);
        // Packed files hold a group per grid; older Enzo wrote one file per grid with the datasets at the top.
        H5Id group(H5Gopen2(file, groupName, H5P_DEFAULT), &H5Gclose);
        std::string prefix = std::string(groupName + 1) + "/";
        if (!group.valid()) {
            H5Eclear2(H5E_DEFAULT);
            group = H5Id(H5Gopen2(file, "/", H5P_DEFAULT), &H5Gclose);
            prefix.clear();
        }
        H5G_info_t info{};
        if (!group.valid() || H5Gget_info(group.get(), &info) < 0)
            throw IoError::atLine(m_hierarchy.path(), g.line,
                                  "cannot list " + path.string() + " for grid " + std::to_string(g.id) + ": " + hdf5Reason());
        std::vector<double> buffer;
        int read = 0;
        for (hsize_t l = 0; l < info.nlinks; ++l) {
            const ssize_t length = H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, l, nullptr, 0, H5P_DEFAULT);
            if (length <= 0 || length > 4096) {
                H5Eclear2(H5E_DEFAULT);
                continue;
            }
            std::string name(static_cast<std::size_t>(length), '\0');
            H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, l, name.data(),
                               static_cast<std::size_t>(length) + 1, H5P_DEFAULT);
            if (name.starts_with("particle_")) continue;
            H5Id dataset(H5Dopen2(group.get(), name.c_str(), H5P_DEFAULT), &H5Dclose);
            if (!dataset.valid()) { // a subgroup or a dangling link
                H5Eclear2(H5E_DEFAULT);
                continue;
            }
            const std::string where = "dataset " + prefix + name + " of grid " + std::to_string(g.id);
            H5Id space(H5Dget_space(dataset.get()), &H5Sclose);
            H5Id type(H5Dget_type(dataset.get()), &H5Tclose);
            if (!space.valid() || !type.valid())
                throw IoError::atLine(m_hierarchy.path(), g.line, path.string() + ": " + where + ": " + hdf5Reason());
            const int rank = H5Sget_simple_extent_ndims(space.get());
            if (rank != 3 || H5Tget_class(type.get()) != H5T_FLOAT) continue; // particles, tables, integers
            hsize_t dims[3] = {0, 0, 0};
            H5Sget_simple_extent_dims(space.get(), dims, nullptr);
            // HDF5 lists the slowest axis first: (z, y, x). Enzo writes the active zone; accept the whole grid
            // with its ghost zones too.
            const bool isActive = dims[0] == static_cast<hsize_t>(active[2]) && dims[1] == static_cast<hsize_t>(active[1]) &&
                                  dims[2] == static_cast<hsize_t>(active[0]);
            const bool isWhole = dims[0] == static_cast<hsize_t>(g.dims[2]) && dims[1] == static_cast<hsize_t>(g.dims[1]) &&
                                 dims[2] == static_cast<hsize_t>(g.dims[0]);
            const haddr_t offset = H5Dget_offset(dataset.get());
            H5Eclear2(H5E_DEFAULT);
            auto fail = [&](const std::string& message) -> IoError {
                if (offset != HADDR_UNDEF) return IoError::atByte(path, offset, where + ": " + message);
                return IoError::atLine(m_hierarchy.path(), g.line, path.string() + ": " + where + ": " + message);
            };
            if (!isActive && !isWhole)
                throw fail("its dimensions " + std::to_string(dims[2]) + " x " + std::to_string(dims[1]) + " x " +
                           std::to_string(dims[0]) + " (x, y, z) match neither the hierarchy's active zone " +
                           std::to_string(active[0]) + " x " + std::to_string(active[1]) + " x " + std::to_string(active[2]) +
                           " nor its GridDimension");
            const std::array<std::int64_t, 3> n = isActive ? active : g.dims;
            const auto count = static_cast<std::size_t>(n[0] * n[1] * n[2]);
            H5Id plist(H5Dget_create_plist(dataset.get()), &H5Pclose);
            if (plist.valid() && H5Pget_layout(plist.get()) == H5D_CONTIGUOUS &&
                H5Dget_storage_size(dataset.get()) < count * H5Tget_size(type.get()))
                throw fail("it stores " + std::to_string(H5Dget_storage_size(dataset.get())) + " bytes for " +
                           std::to_string(count) + " values");
            H5Eclear2(H5E_DEFAULT);
            buffer.resize(count);
            if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0)
                throw fail("cannot read it: " + hdf5Reason());
            const auto factor = m_factors.find(name);
            const double scale = factor == m_factors.end() ? 1.0 : factor->second;
            FieldColumn& out = column(name);
            const std::array<std::int64_t, 3> s = isActive ? std::array<std::int64_t, 3>{0, 0, 0} : g.start;
            for (std::int64_t k = 0; k < active[2]; ++k)
                for (std::int64_t j = 0; j < active[1]; ++j)
                    for (std::int64_t i = 0; i < active[0]; ++i) {
                        if (covered[static_cast<std::size_t>((k * active[1] + j) * active[0] + i)]) continue;
                        const auto at = static_cast<std::size_t>(((k + s[2]) * n[1] + (j + s[1])) * n[0] + (i + s[0]));
                        out.values.push_back(static_cast<float>(buffer[at] * scale));
                    }
            ++read;
        }
        if (read == 0)
            throw IoError::atLine(m_hierarchy.path(), g.baryonLine,
                                  "grid " + std::to_string(g.id) + ": " + path.string() +
                                      " has no 3D floating-point datasets in " + groupName +
                                      (prefix.empty() ? " (no such group) nor at its top level" : ""));
    }
    for (std::size_t f = 0; f < m_fields.size(); ++f)
        if (!given[f] && leaves > 0) {
            m_fields[f].values.resize(m_points.size(), nan);
            ++m_gridsWithoutField[m_fields[f].name];
        }
}

Volume EnzoReader::read() {
    HierarchyParser parser(m_hierarchy);
    std::vector<EnzoGrid> grids = parser.parse();
    if (!parser.hadPointers())
        m_warnings.push_back("the hierarchy has no grid pointers: levels were inferred from the cell widths");
    if (m_parameters) m_factors = readConversionFactors(*m_parameters);
    else
        m_warnings.push_back("no parameter file beside the hierarchy: fields are in Enzo's code units");

    int levels = 0;
    for (const EnzoGrid& g : grids) {
        levels = std::max(levels, g.level + 1);
        // A cell is covered when a child grid contains its centre.
        const auto active = g.active();
        std::vector<char> covered(static_cast<std::size_t>(g.activeCells()), 0);
        for (int c : g.children) {
            const EnzoGrid& child = grids[static_cast<std::size_t>(c - 1)];
            std::array<std::int64_t, 3> lo{}, hi{};
            bool empty = false;
            for (int a = 0; a < 3; ++a) {
                const double w = g.width(a);
                const double from = (child.left[a] - g.left[a]) / w - 0.5;
                const double to = (child.right[a] - g.left[a]) / w - 0.5;
                lo[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(from)));
                hi[a] = std::min<std::int64_t>(active[a] - 1, static_cast<std::int64_t>(std::ceil(to)) - 1);
                empty |= lo[a] > hi[a];
            }
            if (empty) continue;
            for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
                for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
                    for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
                        covered[static_cast<std::size_t>((k * active[1] + j) * active[0] + i)] = 1;
        }
        readGrid(g, covered);
    }

    Volume volume;
    volume.sourcePath = m_hierarchy.path().string();
    std::string converted;
    for (const FieldColumn& f : m_fields)
        if (m_factors.count(f.name)) converted += (converted.empty() ? "" : ", ") + f.name;
    volume.format = "Enzo AMR (" + std::to_string(grids.size()) + " grids, " + std::to_string(levels) + " levels, HDF5" +
                    (converted.empty() ? std::string() : "; CGS units for " + converted) + ")";
    volume.setPositions(m_points);
    for (FieldColumn& f : m_fields) {
        const std::size_t without = m_gridsWithoutField[f.name];
        if (without > 0)
            m_warnings.push_back("field '" + f.name + "' is missing from " + std::to_string(without) +
                                 " grid(s): NaN at their cells");
        volume.addField(f.name, std::move(f.values), f.name);
    }
    volume.warnings = std::move(m_warnings);
    volume.finalize();
    return volume;
}

} // namespace

/// True for an Enzo `.hierarchy` text ("Grid = 1" then GridRank/GridDimension) and for a text parameter file
/// whose NAME.hierarchy sibling exists (one stat call; nothing else is read).
bool looksLikeEnzo(const FileBuffer& file) {
    if (looksLikeHierarchyText(file)) return true;
    // The parameter file (moving7_0010) counts when its NAME.hierarchy sibling exists.
    const std::string_view t = leadingText(file, 4096);
    if (t.empty() || t.find('\0') != std::string_view::npos) return false;
    const std::string_view first = t.substr(0, t.find('\n'));
    if (first.find('=') == std::string_view::npos) return false;
    std::error_code ec;
    return !file.path().empty() && std::filesystem::is_regular_file(siblingHierarchy(file.path()), ec);
}

/// Reads an Enzo AMR output from its hierarchy or its parameter file: one point per leaf cell, at the cell
/// centre (in the hierarchy's units), with every 3D floating-point field. Throws IoError naming the file and the
/// line (hierarchy) or byte offset (HDF5 dataset) for bad or missing input.
Volume readEnzo(const FileBuffer& file, const ReadOptions&) {
    try {
        std::optional<FileBuffer> hierarchy;
        std::optional<FileBuffer> parameters;
        if (looksLikeHierarchyText(file)) {
            const std::filesystem::path p = file.path();
            if (p.extension() == ".hierarchy") {
                std::filesystem::path param = p;
                param.replace_extension();
                std::error_code ec;
                if (std::filesystem::is_regular_file(param, ec)) parameters = FileBuffer::read(param);
            }
        } else {
            const std::filesystem::path sibling = siblingHierarchy(file.path());
            std::error_code ec;
            if (!std::filesystem::is_regular_file(sibling, ec))
                throw IoError::atLine(file.path(), 1,
                                      "expected an Enzo hierarchy ('Grid = 1' followed by GridRank, GridDimension, ...) "
                                      "or a parameter file with a sibling " + sibling.filename().string());
            hierarchy = FileBuffer::read(sibling);
            if (!looksLikeHierarchyText(*hierarchy))
                throw IoError::atLine(sibling, 1, "expected 'Grid = 1' followed by GridRank, GridDimension, ...");
            parameters = file;
        }
        EnzoReader reader(hierarchy ? *hierarchy : file, std::move(parameters));
        return reader.read();
    } catch (const IoError&) {
        throw;
    } catch (const Error& e) {
        throw IoError(file.path(), e.what());
    } catch (const std::bad_alloc&) {
        throw IoError(file.path(), "not enough memory to read this Enzo data set");
    }
}

} // namespace slabcast
