// SPDX-License-Identifier: BSD-3-Clause
// PLOT3D "whole" binary grid (.xyz) and solution (.q) files, 3D, single or multi grid.
//
// PLOT3D has no magic word, so the layout is recognised from the sizes: for every combination of byte
// order, Fortran record markers (4-byte), a leading grid count, float32/float64 and IBLANK we check whether
// the header (grid count, dimensions) and the data it implies explain the file's size. An exact fit wins;
// otherwise the combination that leaves the fewest trailing bytes (writers pad, bluntfinq.bin carries 484
// extra bytes), provided it explains at least half the file. The layout is decided from headers and
// record markers only, so the check is cheap enough for content sniffing.
//
// IBLANK: points whose IBLANK is 0 ("hole" points of overset grids, whose coordinates and values are not
// meant to be used) are left out, with the cells that use them; every other value (1, fringe points,
// negative donor-grid numbers) is kept. VTK keeps such points hidden instead; for a file without IBLANK
// (or with no zero in it) the points and cells are VTK's exactly. Cells are VTK's hexahedra, point
// (i, j, k) being point i + j*ni + k*ni*nj of its grid, grids one after the other.
#include "io/volume_reader.h"

#include "data/memory_budget.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace slabcast {

namespace {

constexpr double kGamma = 1.4;       // ratio of specific heats, as vtkMultiBlockPLOT3DReader
constexpr double kGasConstant = 1.0; // R, as vtkMultiBlockPLOT3DReader
constexpr std::uint64_t kMaxPoints = std::numeric_limits<std::uint32_t>::max(); // cell indices are 32-bit
constexpr std::uint64_t kHuge = std::numeric_limits<std::uint64_t>::max();

std::uint64_t mulSat(std::uint64_t a, std::uint64_t b) {
    if (a == 0 || b == 0) return 0;
    return a > kHuge / b ? kHuge : a * b;
}
std::uint64_t addSat(std::uint64_t a, std::uint64_t b) { return a > kHuge - b ? kHuge : a + b; }

struct Dims {
    std::int64_t i = 0, j = 0, k = 0;
    std::uint64_t points() const { return mulSat(mulSat(std::uint64_t(i), std::uint64_t(j)), std::uint64_t(k)); }
    bool operator==(const Dims&) const = default;
    std::string text() const { return std::to_string(i) + "x" + std::to_string(j) + "x" + std::to_string(k); }
};

enum class Kind { Grid, Solution };

struct Layout {
    std::endian order = std::endian::big;
    bool markers = false;   // Fortran unformatted records: 4-byte length before and after each record
    bool gridCount = false; // a leading record with the number of grids (multi-grid files)
    int precision = 4;      // bytes per real: 4 or 8
    bool iblank = false;    // grids only: an int32 IBLANK per point after z
};

/// A layout that explains a file (or the reason it does not).
struct Attempt {
    Layout layout;
    std::vector<Dims> dims;
    std::vector<std::uint64_t> dimsOffset; // byte of each grid's dimensions
    std::vector<std::uint64_t> dataOffset; // per grid: first real of its data (x, or fsmach for a solution)
    std::uint64_t end = 0;                 // bytes the structure explains
    bool fits = false;
    // Failure: how far the layout got (0: the header makes no sense ... 3: data records framed right),
    // where, and why.
    int progress = 0;
    std::uint64_t claimedPoints = kHuge;
    std::uint64_t errorOffset = 0;
    std::string error;
};

/// Non-throwing reads for the layout search.
struct Probe {
    std::span<const std::byte> data;
    std::endian order;

    bool int32At(std::uint64_t offset, std::int32_t& out) const {
        if (offset > data.size() || data.size() - offset < 4) return false;
        std::memcpy(&out, data.data() + offset, 4);
        if (order != std::endian::native) out = byteSwapped(out);
        return true;
    }
};

std::string precisionName(int precision) { return precision == 4 ? "float32" : "float64"; }
std::string orderName(std::endian order) { return order == std::endian::big ? "big-endian" : "little-endian"; }

Attempt failAt(Attempt a, int progress, std::uint64_t offset, std::string message) {
    a.fits = false;
    a.progress = progress;
    a.errorOffset = offset;
    a.error = std::move(message);
    return a;
}

/// Reads one framed record at `pos`: checks the leading and trailing markers against `bytes`.
/// Returns nullopt when the record is framed right, else what is wrong.
/// `describe()` names the record; it is only called on failure, the search must stay cheap.
template <class Describe>
std::optional<std::string> checkRecord(const Probe& p, std::uint64_t pos, std::uint64_t bytes, Describe describe) {
    std::int32_t lead = 0;
    if (!p.int32At(pos, lead)) return "expected the Fortran record marker before " + describe() + ", the file ends";
    if (std::uint64_t(std::int64_t(lead)) != bytes || lead < 0)
        return "the Fortran record marker before " + describe() + " says " + std::to_string(lead) + " bytes, expected " +
               std::to_string(bytes);
    std::int32_t trail = 0;
    if (bytes > kHuge - pos - 8 || !p.int32At(pos + 4 + bytes, trail))
        return "expected " + describe() + " (" + std::to_string(bytes) + " bytes) and its closing record marker, but only " +
               std::to_string(p.data.size() - std::min<std::uint64_t>(p.data.size(), pos + 4)) + " bytes remain";
    if (trail != lead)
        return "the Fortran record marker after " + describe() + " says " + std::to_string(trail) + " bytes, expected " +
               std::to_string(bytes);
    return std::nullopt;
}

/// Grid count and dimensions. Fills dims/dimsOffset and sets `end` to the first byte after them.
bool parseHeader(const Probe& p, Attempt& a, const char* fileKind) {
    const Layout& l = a.layout;
    const std::uint64_t size = p.data.size();
    std::uint64_t pos = 0;
    std::int64_t grids = 1;
    if (l.gridCount) {
        if (l.markers) {
            if (auto e = checkRecord(p, 0, 4, [] { return std::string("the number of grids"); })) {
                a = failAt(a, 0, 0, *e);
                return false;
            }
            pos = 4;
        }
        std::int32_t n = 0;
        if (!p.int32At(pos, n)) {
            a = failAt(a, 0, pos, std::string("expected the number of grids of the ") + fileKind + ", the file ends");
            return false;
        }
        // Each grid needs at least its 12 bytes of dimensions: refuse counts the file cannot hold.
        if (n < 1 || std::uint64_t(n) > (size - pos) / 12) {
            a = failAt(a, 0, pos,
                       "the number of grids is " + std::to_string(n) + ", expected 1 to " +
                           std::to_string((size - pos) / 12) + " for a file of " + std::to_string(size) + " bytes");
            return false;
        }
        grids = n;
        pos += 4 + (l.markers ? 4 : 0);
    }
    const std::uint64_t dimsBytes = 12 * std::uint64_t(grids);
    if (l.markers) {
        if (auto e = checkRecord(p, pos, dimsBytes, [] { return std::string("the grid dimensions"); })) {
            a = failAt(a, 0, pos, *e);
            return false;
        }
        pos += 4;
    }
    if (pos > size || (size - pos) < dimsBytes) {
        a = failAt(a, 0, pos,
                   "expected the grid dimensions (" + std::to_string(dimsBytes) + " bytes), but only " +
                       std::to_string(pos > size ? 0 : size - pos) + " bytes remain");
        return false;
    }
    // Filled as they are checked: a random file's "grid count" must not allocate before its dimensions fail.
    a.dims.clear();
    a.dimsOffset.clear();
    for (std::int64_t g = 0; g < grids; ++g) {
        std::int32_t v[3] = {0, 0, 0};
        for (int c = 0; c < 3; ++c) p.int32At(pos + 4 * c, v[c]);
        a.dimsOffset.push_back(pos);
        if (v[0] < 1 || v[1] < 1 || v[2] < 1) {
            a = failAt(a, 0, pos,
                       "grid " + std::to_string(g + 1) + " has dimensions " + std::to_string(v[0]) + "x" +
                           std::to_string(v[1]) + "x" + std::to_string(v[2]) + ", expected three positive numbers");
            return false;
        }
        a.dims.push_back({v[0], v[1], v[2]});
        pos += 12;
    }
    if (l.markers) pos += 4;
    a.end = pos;
    a.progress = l.markers ? 2 : 1;
    std::uint64_t total = 0;
    for (const Dims& d : a.dims) total = addSat(total, d.points());
    a.claimedPoints = total;
    return true;
}

/// Checks a layout against a grid (.xyz) or solution (.q) file's bytes, from headers and markers only.
Attempt tryLayout(std::span<const std::byte> data, const Layout& layout, Kind kind) {
    Attempt a;
    a.layout = layout;
    const Probe p{data, layout.order};
    if (!parseHeader(p, a, kind == Kind::Grid ? "grid file" : "solution file")) return a;
    const std::uint64_t size = data.size();
    const std::uint64_t prec = std::uint64_t(layout.precision);
    std::uint64_t pos = a.end;
    a.dataOffset.resize(a.dims.size());
    for (std::size_t g = 0; g < a.dims.size(); ++g) {
        const Dims& d = a.dims[g];
        const std::uint64_t n = d.points();
        auto gridName = [&] {
            return "grid " + std::to_string(g + 1) + " (" + d.text() + ", " + precisionName(layout.precision) + ")";
        };
        // A solution has a record of four reals (fsmach, alpha, re, time) before its five variables.
        if (kind == Kind::Solution) {
            const std::uint64_t headerBytes = 4 * prec;
            if (layout.markers) {
                if (auto e = checkRecord(p, pos, headerBytes, [&] { return "fsmach, alpha, re, time of " + gridName(); }))
                    return failAt(a, std::max(a.progress, 2), pos, *e);
                pos += 4;
            }
            a.dataOffset[g] = pos;
            if (pos > size || headerBytes > size - pos)
                return failAt(a, std::max(a.progress, 1), pos,
                              "expected fsmach, alpha, re, time of " + gridName() + " (" + std::to_string(headerBytes) +
                                  " bytes), but only " + std::to_string(pos > size ? 0 : size - pos) + " bytes remain");
            pos = addSat(pos, headerBytes + (layout.markers ? 4 : 0));
        }
        const std::uint64_t perPoint = kind == Kind::Grid ? 3 * prec + (layout.iblank ? 4 : 0) : 5 * prec;
        const std::uint64_t bytes = mulSat(n, perPoint);
        auto what = [&] {
            return kind == Kind::Grid ? std::string("the x, y, z") + (layout.iblank ? ", IBLANK" : "") + " of " + gridName()
                                      : "the density, momentum and energy of " + gridName();
        };
        if (layout.markers) {
            if (auto e = checkRecord(p, pos, bytes, what)) {
                std::int32_t lead = 0;
                const bool framed = p.int32At(pos, lead) && std::uint64_t(std::int64_t(lead)) == bytes;
                return failAt(a, framed ? 3 : 2, pos, *e);
            }
            pos += 4;
        }
        if (kind == Kind::Grid) a.dataOffset[g] = pos;
        if (pos > size || bytes > size - pos)
            return failAt(a, std::max(a.progress, 1), pos,
                          "expected " + what() + " (" + (bytes == kHuge ? std::string("more than 2^64") : std::to_string(bytes)) +
                              " bytes), but only " + std::to_string(pos > size ? 0 : size - pos) + " bytes remain");
        pos += bytes + (layout.markers ? 4 : 0);
    }
    a.end = pos;
    a.fits = pos <= size;
    return a;
}

std::vector<Layout> allLayouts(Kind kind) {
    std::vector<Layout> out;
    for (std::endian order : {std::endian::big, std::endian::little})
        for (bool markers : {true, false})
            for (bool gridCount : {false, true})
                for (int precision : {4, 8})
                    for (bool iblank : {false, true}) {
                        if (kind == Kind::Solution && iblank) continue;
                        out.push_back({order, markers, gridCount, precision, iblank});
                    }
    return out;
}

/// Trailing bytes are tolerated when they are fewer than 4 per point, the smallest difference between two
/// layouts (float32/float64, IBLANK), so that they cannot hide the data of another reading of the header.
bool acceptable(const Attempt& a, std::uint64_t size) {
    return a.fits && size - a.end < mulSat(4, a.claimedPoints) && size - a.end <= a.end;
}

/// The first exact fit, else the fit with the fewest trailing bytes; nullopt when nothing fits.
std::optional<Attempt> bestFit(std::vector<Attempt>& attempts, std::uint64_t size) {
    const Attempt* best = nullptr;
    for (const Attempt& a : attempts) {
        if (!acceptable(a, size)) continue;
        if (!best || a.end > best->end) best = &a;
        if (a.end == size) break;
    }
    if (!best) return std::nullopt;
    return *best;
}

std::vector<Attempt> tryAll(std::span<const std::byte> data, Kind kind) {
    std::vector<Attempt> out;
    for (const Layout& l : allLayouts(kind)) out.push_back(tryLayout(data, l, kind));
    return out;
}

/// True when the file is better explained as a solution file than as a grid file.
bool solutionBeatsGrid(const std::optional<Attempt>& grid, const std::optional<Attempt>& solution) {
    if (!solution) return false;
    if (!grid) return true;
    return solution->end > grid->end;
}

std::string describeLayout(const Layout& l, const std::vector<Dims>& dims, Kind kind) {
    std::string s = orderName(l.order) + ", " + precisionName(l.precision);
    if (kind == Kind::Grid) s += l.iblank ? ", IBLANK" : ", no IBLANK";
    s += l.markers ? ", Fortran records" : ", no record markers";
    s += l.gridCount ? ", grid count " + std::to_string(dims.size()) + ": " : ", single grid ";
    for (std::size_t g = 0; g < dims.size() && g < 4; ++g) s += (g ? ", " : "") + dims[g].text();
    if (dims.size() > 4) s += ", ...";
    return s;
}

bool looksLikeText(std::span<const std::byte> data) {
    const std::size_t n = std::min<std::size_t>(data.size(), 512);
    if (n == 0) return false;
    for (std::size_t i = 0; i < n; ++i) {
        const auto c = static_cast<unsigned char>(data[i]);
        if (c == 0 || (c < 32 && c != '\n' && c != '\r' && c != '\t')) return false;
    }
    return true;
}

[[noreturn]] void throwNoLayout(const FileBuffer& file, std::vector<Attempt>& attempts, Kind kind) {
    const char* what = kind == Kind::Grid ? "grid (xyz)" : "solution (q)";
    if (looksLikeText(file.bytes()))
        throw IoError::atByte(file.path(), 0,
                              std::string("this looks like text; ASCII PLOT3D ") + what +
                                  " files are not supported, only whole binary (C or Fortran unformatted) files");
    // The most plausible reading: the one that got furthest, then the one that claims the fewest points.
    const Attempt* best = nullptr;
    for (const Attempt& a : attempts)
        if (!best || a.progress > best->progress ||
            (a.progress == best->progress && a.claimedPoints < best->claimedPoints))
            best = &a;
    if (best && best->progress > 0)
        throw IoError::atByte(file.path(), best->errorOffset,
                              best->error + " (reading the file as PLOT3D " + what + ": " +
                                  describeLayout(best->layout, best->dims, kind) + ")");
    if (file.size() < 16)
        throw IoError::atByte(file.path(), file.size(),
                              std::string("expected a PLOT3D ") + what + " header (at least 12 bytes of grid " +
                                  "dimensions), the file ends after " + std::to_string(file.size()) + " bytes");
    throw IoError::atByte(file.path(), 0,
                          std::string("not a PLOT3D whole binary 3D ") + what +
                              " file: no reading of the header (either byte order, with or without Fortran record "
                              "markers and a grid count) gives positive dimensions whose data fit the file's " +
                              std::to_string(file.size()) + " bytes (2D and ASCII files are not supported)");
}

/// Reads `count` reals of the layout's precision at the cursor.
void readReals(ByteCursor& cursor, int precision, std::span<double> out, std::string_view what) {
    if (precision == 4) cursor.readArray<float, double>(out, what);
    else cursor.readArray<double, double>(out, what);
}

std::string lowerCopy(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

/// Candidate names of a grid file's solution: "xyz" -> "q" in the file name (bluntfinxyz.bin ->
/// bluntfinq.bin, name.xyz -> name.q), then grid extensions .x/.g/.grd -> .q.
std::vector<std::filesystem::path> solutionCandidates(const std::filesystem::path& grid) {
    std::vector<std::filesystem::path> out;
    const std::string name = grid.filename().string();
    const std::string lower = lowerCopy(name);
    if (const auto pos = lower.rfind("xyz"); pos != std::string::npos) {
        std::string q = name;
        q.replace(pos, 3, std::isupper(static_cast<unsigned char>(name[pos])) ? "Q" : "q");
        out.push_back(grid.parent_path() / q);
    }
    const std::string ext = lowerCopy(grid.extension().string());
    if (ext == ".x" || ext == ".g" || ext == ".grd" || ext == ".xyz") {
        std::filesystem::path q = grid;
        q.replace_extension(".q");
        if (std::find(out.begin(), out.end(), q) == out.end()) out.push_back(q);
    }
    return out;
}

std::vector<Layout> solutionLayouts(const Layout& grid) {
    // The grid's own settings first, then every other combination.
    std::vector<Layout> out;
    const std::endian other = grid.order == std::endian::big ? std::endian::little : std::endian::big;
    for (std::endian order : {grid.order, other})
        for (bool markers : {grid.markers, !grid.markers})
            for (bool gridCount : {grid.gridCount, !grid.gridCount})
                for (int precision : {grid.precision, 12 - grid.precision})
                    out.push_back({order, markers, gridCount, precision, false});
    return out;
}

/// Finds the layout of a solution file for a grid: its dimensions must be the grid's.
Attempt solutionLayout(const FileBuffer& q, const Attempt& grid) {
    std::vector<Attempt> attempts;
    for (const Layout& l : solutionLayouts(grid.layout)) {
        Attempt a = tryLayout(q.bytes(), l, Kind::Solution);
        if (a.progress > 0 || a.fits) {
            // Dimensions must match the grid's; a header that reads differently ranks below one that matches.
            std::optional<std::string> mismatch;
            std::uint64_t at = 0;
            if (a.dims.size() != grid.dims.size()) {
                mismatch = "the solution file has " + std::to_string(a.dims.size()) + " grids, the grid file " +
                           std::to_string(grid.dims.size());
            } else {
                for (std::size_t g = 0; g < a.dims.size() && !mismatch; ++g)
                    if (!(a.dims[g] == grid.dims[g])) {
                        mismatch = "grid " + std::to_string(g + 1) + " of the solution is " + a.dims[g].text() +
                                   ", but grid " + std::to_string(g + 1) + " of the grid file is " + grid.dims[g].text();
                        at = a.dimsOffset[g];
                    }
            }
            if (mismatch) a = failAt(a, 1, at, *mismatch);
            else a.progress += 2; // header matches the grid: failures past this point are the interesting ones
        }
        attempts.push_back(std::move(a));
    }
    // An exact fit first; else the grid's own layout with trailing bytes; else another layout with the grid's
    // precision and trailing bytes. (A truncated float64 file must not pass for a float32 one with padding.)
    for (const Attempt& a : attempts)
        if (a.fits && a.end == q.size()) return a;
    if (acceptable(attempts.front(), q.size())) return attempts.front();
    {
        std::vector<Attempt> samePrecision;
        for (const Attempt& a : attempts)
            if (a.layout.precision == grid.layout.precision) samePrecision.push_back(a);
        if (auto fit = bestFit(samePrecision, q.size())) return *fit;
    }
    const Attempt* best = nullptr;
    for (const Attempt& a : attempts)
        if (!best || a.progress > best->progress) best = &a;
    if (best && best->progress > 0)
        throw IoError::atByte(q.path(), best->errorOffset,
                              best->error + " (reading the file as a PLOT3D solution: " +
                                  describeLayout(best->layout, best->dims.empty() ? grid.dims : best->dims,
                                                 Kind::Solution) +
                                  ")");
    throwNoLayout(q, attempts, Kind::Solution);
}

std::string shortNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", v);
    return buf;
}

/// A grid with IBLANK cut short (by a byte, or at 90%) also reads as the same grid without IBLANK and trailing
/// bytes: the header cannot tell them apart, nor can the solution (its dimensions are the same either way).
/// So a grid without IBLANK and without record markers (with them the framing decides) may end in zero
/// padding shorter than half an IBLANK array, and gets a warning saying so; other trailing bytes, which may
/// be the IBLANK or the next grid of a cut file, are refused (issue 20). Returns the warning, if any.
std::optional<std::string> checkGridTail(const FileBuffer& file, const Attempt& grid) {
    if (grid.layout.iblank || grid.layout.markers || grid.end >= file.size()) return std::nullopt;
    const std::uint64_t trailing = file.size() - grid.end;
    const std::uint64_t iblankBytes = mulSat(4, grid.claimedPoints);
    if (trailing >= iblankBytes) return std::nullopt; // cannot be a cut IBLANK (acceptable() refuses it anyway)
    const auto tail = file.bytes().subspan(grid.end);
    const bool zeros = std::all_of(tail.begin(), tail.end(), [](std::byte b) { return b == std::byte{0}; });
    if (zeros && trailing < iblankBytes / 2)
        return std::to_string(trailing) + " zero bytes after the grid ignored (padding, or an IBLANK array cut at "
                                          "its start?)";
    Layout withIblank = grid.layout;
    withIblank.iblank = true;
    throw IoError::atByte(file.path(), file.size(),
                          "the file ends " + std::to_string(iblankBytes - trailing) + " bytes short of a grid with " +
                              "IBLANK (" + describeLayout(withIblank, grid.dims, Kind::Grid) + ": " +
                              std::to_string(grid.end + iblankBytes) + " bytes), and read without IBLANK it leaves " +
                              std::to_string(trailing) +
                              " bytes unexplained: a truncated file? Refusing a size that fits neither layout");
}

} // namespace

/// True when some PLOT3D layout (byte order, record markers, grid count, precision, IBLANK) explains the
/// file's size from its header alone; also true for a solution (q) file, so that readPlot3d can tell the user
/// to open the grid. False for text and for files with non-positive or oversized dimensions. Reads only
/// headers and record markers.
bool looksLikePlot3dGrid(const FileBuffer& file) {
    if (file.size() < 12 || looksLikeText(file.bytes())) return false;
    // A solution file is accepted too, so that readPlot3d can tell the user to open the grid instead.
    for (Kind kind : {Kind::Grid, Kind::Solution})
        for (const Layout& l : allLayouts(kind))
            if (acceptable(tryLayout(file.bytes(), l, kind), file.size())) return true;
    return false;
}

/// Reads a PLOT3D whole binary grid and its solution (options.plot3dSolution, else a sibling file with "q"
/// for "xyz" in its name, else the grid alone with a warning). Throws IoError naming the file and the byte
/// where it went wrong: no layout explains the file, truncation, mismatched solution dimensions, NaN
/// coordinates, a solution file given as the grid.
Volume readPlot3d(const FileBuffer& file, const ReadOptions& options) {
    const std::filesystem::path& path = file.path();
    if (file.empty()) throw IoError::atByte(path, 0, "the file is empty, expected a PLOT3D grid");

    std::vector<Attempt> gridAttempts = tryAll(file.bytes(), Kind::Grid);
    std::optional<Attempt> grid = bestFit(gridAttempts, file.size());
    {
        std::vector<Attempt> qAttempts = tryAll(file.bytes(), Kind::Solution);
        std::optional<Attempt> asSolution = bestFit(qAttempts, file.size());
        if (solutionBeatsGrid(grid, asSolution))
            throw IoError::atByte(path, 0,
                                  "this is a PLOT3D solution (q) file (" +
                                      describeLayout(asSolution->layout, asSolution->dims, Kind::Solution) +
                                      "); open its grid (xyz) file instead, the solution is found beside it");
    }
    if (!grid) throwNoLayout(file, gridAttempts, Kind::Grid);
    const std::optional<std::string> tailWarning = checkGridTail(file, *grid);
    const Layout& layout = grid->layout;

    std::uint64_t totalPoints = 0;
    for (const Dims& d : grid->dims) totalPoints += d.points();
    if (auto shortfall = pointMemoryShortfall(totalPoints))
        throw IoError::atByte(path, grid->dimsOffset[0],
                              "the grids have " + std::to_string(totalPoints) + " points in all: " + *shortfall);
    if (totalPoints > kMaxPoints)
        throw IoError::atByte(path, grid->dimsOffset[0],
                              "the grids have " + std::to_string(totalPoints) + " points in all; at most " +
                                  std::to_string(kMaxPoints) + " are supported");

    Volume volume;
    volume.sourcePath = path.string();

    // ---- coordinates and IBLANK ----
    std::vector<glm::dvec3> points(totalPoints);
    std::vector<std::int32_t> iblank(layout.iblank ? totalPoints : 0);
    std::vector<std::uint64_t> gridStart(grid->dims.size() + 1, 0);
    {
        std::vector<double> x, y, z;
        for (std::size_t g = 0; g < grid->dims.size(); ++g) {
            const Dims& d = grid->dims[g];
            const std::size_t n = d.points();
            const std::uint64_t base = gridStart[g];
            gridStart[g + 1] = base + n;
            const std::string name = "grid " + std::to_string(g + 1);
            ByteCursor cursor(file, grid->dataOffset[g], layout.order);
            x.resize(n);
            y.resize(n);
            z.resize(n);
            readReals(cursor, layout.precision, x, "the x coordinates of " + name);
            readReals(cursor, layout.precision, y, "the y coordinates of " + name);
            readReals(cursor, layout.precision, z, "the z coordinates of " + name);
            if (layout.iblank)
                cursor.readArray<std::int32_t, std::int32_t>(std::span(iblank).subspan(base, n), "the IBLANK of " + name);
            for (std::size_t p = 0; p < n; ++p) {
                const double c[3] = {x[p], y[p], z[p]};
                for (int axis = 0; axis < 3; ++axis)
                    if (!std::isfinite(c[axis])) {
                        const std::uint64_t offset = grid->dataOffset[g] + (std::uint64_t(axis) * n + p) * layout.precision;
                        const std::uint64_t ni = std::uint64_t(d.i), nj = std::uint64_t(d.j);
                        const std::uint64_t i = p % ni, j = (p / ni) % nj, k = p / (ni * nj);
                        throw IoError::atByte(path, offset,
                                              name + " point (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                                                  std::to_string(k) + ") has a non-finite " + "xyz"[axis] +
                                                  " coordinate (" + shortNumber(c[axis]) + ")");
                    }
                points[base + p] = {x[p], y[p], z[p]};
            }
        }
    }

    if (const auto far = findFarPoint(points.size(), [&](std::size_t p) { return points[p]; })) {
        std::size_t g = 0;
        while (far->index >= gridStart[g + 1]) ++g;
        const std::uint64_t p = far->index - gridStart[g];
        throw IoError::atByte(path, grid->dataOffset[g] + p * std::uint64_t(layout.precision),
                              "grid " + std::to_string(g + 1) + ": " + far->message);
    }

    // Points kept: all, or those whose IBLANK is not 0.
    constexpr std::uint32_t kDropped = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> remap;
    std::size_t kept = totalPoints;
    if (layout.iblank) {
        remap.assign(totalPoints, kDropped);
        kept = 0;
        for (std::size_t p = 0; p < totalPoints; ++p)
            if (iblank[p] != 0) remap[p] = std::uint32_t(kept++);
    }
    auto keptIndex = [&](std::uint64_t p) { return remap.empty() ? std::uint32_t(p) : remap[p]; };

    try { // an absurd coordinate (Volume::setPositions) is this file's error
        if (kept == totalPoints) {
            volume.setPositions(points);
        } else {
            std::vector<glm::dvec3> keptPoints;
            keptPoints.reserve(kept);
            for (std::size_t p = 0; p < totalPoints; ++p)
                if (remap[p] != kDropped) keptPoints.push_back(points[p]);
            volume.setPositions(keptPoints);
        }
    } catch (const IoError&) {
        throw;
    } catch (const Error& e) {
        throw IoError(path, e.what());
    }

    // ---- cells: VTK's hexahedra of each grid ----
    std::size_t blankedCells = 0;
    for (std::size_t g = 0; g < grid->dims.size() && options.keepCells; ++g) {
        const Dims& d = grid->dims[g];
        const std::uint64_t base = gridStart[g];
        const std::uint64_t ni = std::uint64_t(d.i), nij = std::uint64_t(d.i * d.j);
        for (std::int64_t k = 0; k + 1 < d.k; ++k)
            for (std::int64_t j = 0; j + 1 < d.j; ++j)
                for (std::int64_t i = 0; i + 1 < d.i; ++i) {
                    const std::uint64_t p = base + std::uint64_t(i) + std::uint64_t(j) * ni + std::uint64_t(k) * nij;
                    const std::uint64_t raw[8] = {p,       p + 1,       p + 1 + ni,       p + ni,
                                                  p + nij, p + nij + 1, p + nij + 1 + ni, p + nij + ni};
                    std::array<std::uint32_t, 8> corners{};
                    bool blanked = false;
                    for (int c = 0; c < 8; ++c) {
                        corners[c] = keptIndex(raw[c]);
                        blanked |= corners[c] == kDropped;
                    }
                    if (blanked) ++blankedCells;
                    else volume.cells.add(CellType::Hexahedron, corners);
                }
    }

    volume.format = "PLOT3D whole binary (" + describeLayout(layout, grid->dims, Kind::Grid) + ")";
    if (layout.iblank && kept < totalPoints)
        volume.warnings.push_back(std::to_string(totalPoints - kept) + " of " + std::to_string(totalPoints) +
                                  " points are blanked (IBLANK = 0) and were left out" +
                                  (options.keepCells ? ", with the " + std::to_string(blankedCells) + " cells that use them"
                                                     : std::string()));

    // ---- solution ----
    std::filesystem::path qPath = options.plot3dSolution;
    if (qPath.empty()) {
        const auto candidates = solutionCandidates(path);
        for (const auto& c : candidates) {
            std::error_code ec;
            if (std::filesystem::is_regular_file(c, ec)) {
                qPath = c;
                break;
            }
        }
        if (qPath.empty()) {
            std::string looked;
            for (const auto& c : candidates) looked += (looked.empty() ? "" : ", ") + c.filename().string();
            volume.warnings.push_back("no PLOT3D solution (q) file found" +
                                      (looked.empty() ? std::string() : " (looked for " + looked + ")") +
                                      "; only the grid was read");
        }
    }
    if (!qPath.empty()) {
        const FileBuffer q = FileBuffer::read(qPath);
        if (q.empty()) throw IoError::atByte(qPath, 0, "the solution file is empty");
        const Attempt sol = solutionLayout(q, *grid);
        const int prec = sol.layout.precision;
        std::vector<double> density(kept), energy(kept), momentum(3 * kept);
        std::vector<double> block;
        double conditions[4] = {0, 0, 0, 0};
        for (std::size_t g = 0; g < sol.dims.size(); ++g) {
            const std::size_t n = sol.dims[g].points();
            const std::string name = "grid " + std::to_string(g + 1);
            ByteCursor cursor(q, sol.dataOffset[g], sol.layout.order);
            double header[4];
            readReals(cursor, prec, header, "fsmach, alpha, re, time of " + name);
            if (g == 0) std::copy(header, header + 4, conditions);
            if (sol.layout.markers) cursor.skip(8, "the record markers around the solution of " + name);
            block.resize(n);
            static constexpr const char* kVariables[5] = {"density", "x momentum", "y momentum", "z momentum",
                                                          "stagnation energy"};
            for (int v = 0; v < 5; ++v) {
                readReals(cursor, prec, block, std::string("the ") + kVariables[v] + " of " + name);
                for (std::size_t p = 0; p < n; ++p) {
                    const std::uint32_t to = keptIndex(gridStart[g] + p);
                    if (to == kDropped) continue;
                    if (v == 0) density[to] = block[p];
                    else if (v == 4) energy[to] = block[p];
                    else momentum[3 * std::size_t(to) + (v - 1)] = block[p];
                }
            }
        }
        // Derived quantities as vtkMultiBlockPLOT3DReader computes them (a zero density counts as 1 there).
        std::vector<double> pressure(kept), temperature(kept), speed(kept), velocity(3 * kept);
        for (std::size_t p = 0; p < kept; ++p) {
            const double rho = density[p] != 0.0 ? density[p] : 1.0;
            const double u = momentum[3 * p] / rho, v = momentum[3 * p + 1] / rho, w = momentum[3 * p + 2] / rho;
            const double v2 = u * u + v * v + w * w;
            pressure[p] = (kGamma - 1.0) * (energy[p] - 0.5 * rho * v2);
            temperature[p] = pressure[p] / (rho * kGasConstant);
            speed[p] = std::sqrt(v2);
            velocity[3 * p] = u;
            velocity[3 * p + 1] = v;
            velocity[3 * p + 2] = w;
        }
        volume.addArray("Density", 1, density);
        volume.addArray("Momentum", 3, momentum);
        volume.addArray("StagnationEnergy", 1, energy);
        volume.addArray("Pressure", 1, pressure);
        volume.addArray("Temperature", 1, temperature);
        volume.addArray("VelocityMagnitude", 1, speed);
        volume.addArray("Velocity", 3, velocity);
        // VTK's own VelocityMagnitude array already is the vector's magnitude: do not list it twice.
        std::erase_if(volume.fields, [](const Field& f) { return f.name == "Velocity_Magnitude"; });
        volume.format += " + solution " + qPath.filename().string() + " (Mach " + shortNumber(conditions[0]) +
                         ", alpha " + shortNumber(conditions[1]) + ", Re " + shortNumber(conditions[2]) + ", time " +
                         shortNumber(conditions[3]) + ")";
        if (q.size() > sol.end)
            volume.warnings.push_back("the solution file has " + std::to_string(q.size() - sol.end) +
                                      " bytes after its data; they were ignored");
    }
    if (tailWarning)
        volume.warnings.push_back("the grid file: " + *tailWarning);
    else if (file.size() > grid->end)
        volume.warnings.push_back("the grid file has " + std::to_string(file.size() - grid->end) +
                                  " bytes after its data; they were ignored");
    volume.finalize();
    return volume;
}

} // namespace slabcast
