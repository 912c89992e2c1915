// SPDX-License-Identifier: BSD-3-Clause
#include "data/volume.h"

#include "data/error.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

namespace slabcast {

void Bounds::extend(const glm::dvec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
}

double Bounds::diagonal() const { return isEmpty() ? 0.0 : glm::length(max - min); }

int cornerCount(CellType type) {
    switch (type) {
    case CellType::Tetra: return 4;
    case CellType::Hexahedron: return 8;
    case CellType::Wedge: return 6;
    case CellType::Pyramid: return 5;
    case CellType::Voxel: return 8;
    case CellType::PentagonalPrism: return 10;
    case CellType::HexagonalPrism: return 12;
    case CellType::Polyhedron: return 0;
    }
    return 0;
}

std::string_view cellTypeName(CellType type) {
    switch (type) {
    case CellType::Tetra: return "tetra";
    case CellType::Hexahedron: return "hexahedron";
    case CellType::Wedge: return "wedge";
    case CellType::Pyramid: return "pyramid";
    case CellType::Voxel: return "voxel";
    case CellType::PentagonalPrism: return "pentagonal prism";
    case CellType::HexagonalPrism: return "hexagonal prism";
    case CellType::Polyhedron: return "polyhedron";
    }
    return "unknown";
}

void Cells::add(CellType type, std::span<const std::uint32_t> corners) {
    assert(type != CellType::Polyhedron);
    types.push_back(type);
    connectivity.insert(connectivity.end(), corners.begin(), corners.end());
    offsets.push_back(connectivity.size());
    if (!faceOffsets.empty()) faceOffsets.push_back(faceStream.size());
}

void Cells::addPolyhedron(std::span<const std::uint32_t> points, std::span<const std::uint32_t> faces) {
    if (faceOffsets.empty()) faceOffsets.assign(types.size() + 1, 0); // the cells so far have no faces
    types.push_back(CellType::Polyhedron);
    connectivity.insert(connectivity.end(), points.begin(), points.end());
    offsets.push_back(connectivity.size());
    faceStream.insert(faceStream.end(), faces.begin(), faces.end());
    faceOffsets.push_back(faceStream.size());
}

void Cells::append(const Cells& other, std::uint32_t base) {
    std::vector<std::uint32_t> shifted, shiftedFaces;
    for (std::size_t c = 0; c < other.size(); ++c) {
        const auto corners = other.corners(c);
        shifted.assign(corners.begin(), corners.end());
        for (std::uint32_t& v : shifted) v += base;
        if (other.types[c] != CellType::Polyhedron) {
            add(other.types[c], shifted);
            continue;
        }
        // Counts and corners alternate in a face stream: shift the corners only.
        const auto faces = other.faces(c);
        shiftedFaces.assign(faces.begin(), faces.end());
        for (std::size_t k = 0; k < shiftedFaces.size();) {
            const std::size_t n = shiftedFaces[k];
            for (std::size_t j = k + 1; j <= k + n && j < shiftedFaces.size(); ++j) shiftedFaces[j] += base;
            k += 1 + n;
        }
        addPolyhedron(shifted, shiftedFaces);
    }
}

void Cells::clear() {
    types.clear();
    offsets.assign(1, 0);
    connectivity.clear();
    faceOffsets.clear();
    faceStream.clear();
}

std::size_t Cells::memoryBytes() const {
    return types.capacity() * sizeof(CellType) + offsets.capacity() * sizeof(std::uint64_t) +
           connectivity.capacity() * sizeof(std::uint32_t) + faceOffsets.capacity() * sizeof(std::uint64_t) +
           faceStream.capacity() * sizeof(std::uint32_t);
}

std::optional<std::string> checkFaceStream(std::span<const std::uint32_t> stream, std::size_t pointCount) {
    std::size_t faces = 0;
    for (std::size_t k = 0; k < stream.size(); ++faces) {
        const std::uint32_t n = stream[k];
        const std::string face = "face " + std::to_string(faces) + " at value " + std::to_string(k);
        if (n < 3) return face + " has " + std::to_string(n) + " corners, expected at least 3";
        if (n > stream.size() - k - 1)
            return face + " claims " + std::to_string(n) + " corners, but " + std::to_string(stream.size() - k - 1) +
                   " values remain";
        for (std::size_t j = k + 1; j <= k + n; ++j)
            if (stream[j] >= pointCount)
                return face + " refers to point " + std::to_string(stream[j]) + ", but there are only " +
                       std::to_string(pointCount) + " points";
        k += 1 + n;
    }
    if (faces < 4) return std::to_string(faces) + " faces, expected at least 4 for a polyhedron";
    return std::nullopt;
}

namespace {

struct TypeName {
    int id;
    const char* singular;
    const char* plural;
};

// vtkCellType.h: every known type a reader skips.
constexpr TypeName kVtkSkipped[] = {
    {0, "empty cell", "empty cells"},
    {1, "vertex", "vertices"},
    {2, "poly-vertex", "poly-vertices"},
    {3, "line", "lines"},
    {4, "poly-line", "poly-lines"},
    {5, "triangle", "triangles"},
    {6, "triangle strip", "triangle strips"},
    {7, "polygon", "polygons"},
    {8, "pixel", "pixels"},
    {9, "quad", "quads"},
    {21, "quadratic edge", "quadratic edges"},
    {22, "quadratic triangle", "quadratic triangles"},
    {23, "quadratic quad", "quadratic quads"},
    {28, "biquadratic quad", "biquadratic quads"},
    {30, "quadratic-linear quad", "quadratic-linear quads"},
    {34, "biquadratic triangle", "biquadratic triangles"},
    {35, "cubic line", "cubic lines"},
    {36, "quadratic polygon", "quadratic polygons"},
    {41, "convex point set", "convex point sets"},
    {51, "parametric curve", "parametric curves"},
    {52, "parametric surface", "parametric surfaces"},
    {53, "parametric tri-surface", "parametric tri-surfaces"},
    {54, "parametric quad-surface", "parametric quad-surfaces"},
    {55, "parametric tetra region", "parametric tetra regions"},
    {56, "parametric hex region", "parametric hex regions"},
    {60, "higher-order edge", "higher-order edges"},
    {61, "higher-order triangle", "higher-order triangles"},
    {62, "higher-order quad", "higher-order quads"},
    {63, "higher-order polygon", "higher-order polygons"},
    {64, "higher-order tetrahedron", "higher-order tetrahedra"},
    {65, "higher-order wedge", "higher-order wedges"},
    {66, "higher-order pyramid", "higher-order pyramids"},
    {67, "higher-order hexahedron", "higher-order hexahedra"},
    {68, "Lagrange curve", "Lagrange curves"},
    {69, "Lagrange triangle", "Lagrange triangles"},
    {70, "Lagrange quadrilateral", "Lagrange quadrilaterals"},
    {75, "Bezier curve", "Bezier curves"},
    {76, "Bezier triangle", "Bezier triangles"},
    {77, "Bezier quadrilateral", "Bezier quadrilaterals"},
};

// Gmsh element types (GmshDefines.h) the Gmsh reader skips, by the shape they have.
std::pair<const char*, const char*> gmshName(int id) {
    switch (id) {
    case 15: return {"point", "points"};
    case 1: case 8: case 26: case 27: case 28: case 62: case 63: case 64: case 65: case 66:
        return {"line", "lines"};
    case 2: case 9: case 20: case 21: case 22: case 23: case 24: case 25: case 42: case 43: case 44: case 45:
    case 46: case 52: case 53: case 54: case 55: case 56: case 138:
        return {"triangle", "triangles"};
    case 3: case 10: case 16: case 36: case 37: case 38: case 39: case 40: case 41: case 47: case 48: case 49:
    case 50: case 51: case 57: case 58: case 59: case 60: case 61:
        return {"quadrangle", "quadrangles"};
    case 140: return {"trihedron", "trihedra"};
    case 84: case 85: case 86: case 87: case 88: case 89: case 132: return {"order-0 element", "order-0 elements"};
    default: return {"element", "elements"};
    }
}

} // namespace

std::string_view skippedTypeName(SkippedCells::Type type, bool plural) {
    if (type.scheme == CellTypeScheme::Gmsh) {
        const auto [one, many] = gmshName(type.id);
        return plural ? many : one;
    }
    for (const TypeName& t : kVtkSkipped)
        if (t.id == type.id) return plural ? t.plural : t.singular;
    return plural ? "cells of type" : "cell type";
}

void SkippedCells::add(CellTypeScheme scheme, int id, std::size_t count) {
    if (count > 0) byType[Type{scheme, id}] += count;
}

void SkippedCells::add(const SkippedCells& other) {
    for (const auto& [type, count] : other.byType) byType[type] += count;
}

std::size_t SkippedCells::total() const {
    std::size_t n = 0;
    for (const auto& [type, count] : byType) n += count;
    return n;
}

std::string SkippedCells::describe() const {
    std::string out;
    for (const auto& [type, count] : byType) {
        if (!out.empty()) out += ", ";
        out += std::to_string(count) + " " + std::string(skippedTypeName(type, count != 1)) + " (" +
               (type.scheme == CellTypeScheme::Gmsh ? "Gmsh type " : "type ") + std::to_string(type.id) + ")";
    }
    return out;
}

namespace {

std::string shortNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

/// "point 417 at (0.7, 1e+37, 0.4)", for messages.
std::string pointText(std::size_t index, const glm::dvec3& p) {
    return "point " + std::to_string(index) + " at (" + shortNumber(p.x) + ", " + shortNumber(p.y) + ", " +
           shortNumber(p.z) + ")";
}

// Positions are float offsets from the centre of the bounds: a span beyond this overflows them.
constexpr double kMaxFloatExtent = 1e38;

struct Outlier {
    std::size_t index = 0;
    double distance = 0.0, scale = 0.0;
};

// A point that the data's own extent cannot hold (issue 20, defect 4): one coordinate damaged into 1e37 puts
// the centre of the bounds half way out, where float offsets no longer tell the other points apart. The
// extent is measured robustly, by the central 98% of the coordinates on each axis (or, when those coincide,
// the median distance of the other points from them), from the median; a point farther than 10^6 times that
// is refused: against it every other point would be resolved in fewer than about 16 float steps. Legitimate
// data (far fields of CFD meshes at 10^3-10^4 body lengths, AMR boxes) stays far below the bound; the
// damage seen (a flipped exponent bit: 1e37, -6.9e152) far above it. Refusing rather than dropping: a NaN
// coordinate is refused too, and dropping a point would silently change the cells and fields that use it.
// Runs on the double coordinates (float offsets from a centre the bad point has moved would have collapsed
// already). O(n) (nth_element), one coordinate array of doubles at a time.
std::optional<Outlier> farOutlier(std::size_t n, const std::function<glm::dvec3(std::size_t)>& get) {
    constexpr double kFar = 1e6;
    if (n < 3) return std::nullopt;
    const std::size_t trim = std::max<std::size_t>(1, n / 100);
    if (2 * trim >= n) return std::nullopt;
    std::vector<double> v(n);
    glm::dvec3 median(0.0);
    double scale = 0.0;
    for (int a = 0; a < 3; ++a) {
        for (std::size_t i = 0; i < n; ++i) v[i] = get(i)[a];
        std::nth_element(v.begin(), v.begin() + trim, v.end());
        const double lo = v[trim];
        std::nth_element(v.begin() + trim, v.begin() + (n - 1 - trim), v.end());
        const double hi = v[n - 1 - trim];
        std::nth_element(v.begin() + trim, v.begin() + n / 2, v.begin() + (n - 1 - trim));
        median[a] = v[n / 2];
        scale = std::max(scale, hi - lo);
    }
    auto distance = [&](const glm::dvec3& q) {
        const glm::dvec3 d = glm::abs(q - median);
        return std::max({d.x, d.y, d.z});
    };
    if (!(scale > 0.0)) {
        // The central points coincide: the typical distance of the others from them is the extent.
        std::size_t m = 0;
        for (std::size_t i = 0; i < n; ++i)
            if (const double d = distance(get(i)); d > 0.0) v[m++] = d;
        if (m == 0) return std::nullopt;
        std::nth_element(v.begin(), v.begin() + m / 2, v.begin() + m);
        scale = v[m / 2];
    }
    for (std::size_t i = 0; i < n; ++i)
        if (const double d = distance(get(i)); d > kFar * scale) return Outlier{i, d, scale};
    return std::nullopt;
}

} // namespace

std::optional<FarPoint> findFarPoint(std::size_t count, const std::function<glm::dvec3(std::size_t)>& get) {
    const auto far = farOutlier(count, get);
    if (!far) return std::nullopt;
    return FarPoint{far->index, pointText(far->index, get(far->index)) + " lies " + shortNumber(far->distance) +
                                    " from the median of the points, more than 10^6 times their robust extent (" +
                                    shortNumber(far->scale) +
                                    "): a damaged coordinate? Against it, float positions would merge the other "
                                    "points"};
}

void Volume::setPositions(std::size_t count, const std::function<glm::dvec3(std::size_t)>& get) {
    Bounds b;
    for (std::size_t i = 0; i < count; ++i) {
        const glm::dvec3 p = get(i);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error("point " + std::to_string(i) + " has a non-finite coordinate (" + std::to_string(p.x) +
                        ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + ")");
        b.extend(p);
    }
    m_bounds = b;
    origin = b.isEmpty() ? glm::dvec3(0.0) : b.centre();
    if (const auto far = findFarPoint(count, get)) throw Error(far->message);
    const glm::dvec3 extent = b.size();
    const double widest = std::max({extent.x, extent.y, extent.z});
    if (widest > kMaxFloatExtent) {
        // Offsets from the centre would overflow float: name the first point on the widest axis' far side.
        const int axis = widest == extent.x ? 0 : widest == extent.y ? 1 : 2;
        std::size_t far = 0;
        for (std::size_t i = 0; i < count; ++i)
            if (get(i)[axis] == b.max[axis] || get(i)[axis] == b.min[axis]) {
                far = i;
                break;
            }
        throw Error(pointText(far, get(far)) + " makes the points span " + shortNumber(widest) +
                    ", beyond what Slabcast's float positions hold (a damaged coordinate?)");
    }
    positions.resize(count);
    for (std::size_t i = 0; i < count; ++i) positions[i] = glm::vec3(get(i) - origin);
}

void Volume::setPositions(std::span<const glm::dvec3> points) {
    setPositions(points.size(), [&](std::size_t i) { return points[i]; });
}

Field& Volume::addField(std::string name, std::vector<float> values, std::string array, int component) {
    if (values.size() != positions.size())
        throw Error("field '" + name + "' has " + std::to_string(values.size()) + " values for " +
                    std::to_string(positions.size()) + " points");
    Field f;
    f.array = array.empty() ? name : std::move(array);
    f.name = std::move(name);
    f.component = component;
    f.values = std::move(values);
    fields.push_back(std::move(f));
    return fields.back();
}

void Volume::addArray(const std::string& name, int components, std::span<const double> interleaved) {
    if (components < 1) throw Error("array '" + name + "' has " + std::to_string(components) + " components");
    const std::size_t n = positions.size();
    if (interleaved.size() != n * static_cast<std::size_t>(components))
        throw Error("array '" + name + "' has " + std::to_string(interleaved.size()) + " values, expected " +
                    std::to_string(n) + " points x " + std::to_string(components) + " components");
    if (components == 1) {
        addField(name, std::vector<float>(interleaved.begin(), interleaved.end()), name, -1);
        return;
    }
    std::vector<float> magnitude(n);
    for (std::size_t i = 0; i < n; ++i) {
        double sum = 0.0;
        for (int c = 0; c < components; ++c) {
            const double v = interleaved[i * components + c];
            sum += v * v;
        }
        magnitude[i] = static_cast<float>(std::sqrt(sum));
    }
    addField(name + "_Magnitude", std::move(magnitude), name, -1);
    static constexpr const char* kXyz[] = {"_X", "_Y", "_Z"};
    for (int c = 0; c < components; ++c) {
        std::vector<float> values(n);
        for (std::size_t i = 0; i < n; ++i) values[i] = static_cast<float>(interleaved[i * components + c]);
        const std::string suffix = components == 3 ? kXyz[c] : "_" + std::to_string(c);
        addField(name + suffix, std::move(values), name, c);
    }
}

const Field* Volume::findField(std::string_view name) const {
    for (const Field& f : fields)
        if (f.name == name) return &f;
    return nullptr;
}

void Volume::setRelativePositions(const glm::dvec3& newOrigin, std::vector<glm::vec3> relative,
                                  const Bounds& bounds) {
    for (std::size_t i = 0; i < relative.size(); ++i) {
        const glm::vec3& p = relative[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error("point " + std::to_string(i) + " has a non-finite coordinate");
    }
    origin = newOrigin;
    positions = std::move(relative);
    m_bounds = bounds;
}

Volume Volume::gather(std::span<const std::uint32_t> indices) const {
    Volume out;
    out.sourcePath = sourcePath;
    out.format = format;
    out.origin = origin;
    out.m_bounds = m_bounds;
    out.positions.resize(indices.size());
    for (std::size_t i = 0; i < indices.size(); ++i) {
        if (indices[i] >= positions.size())
            throw Error("gather: point " + std::to_string(indices[i]) + " outside the " +
                        std::to_string(positions.size()) + " points");
        out.positions[i] = positions[indices[i]];
    }
    for (const Field& f : fields) {
        std::vector<float> values(indices.size());
        for (std::size_t i = 0; i < indices.size(); ++i)
            values[i] = f.values[indices[i]];
        out.addField(f.name, std::move(values), f.array, f.component);
    }
    return out;
}

void Volume::finalize() {
    finalize(true);
}

void Volume::finalize(bool computeSpacingStatistics) {
    const std::size_t n = positions.size();
    for (std::size_t c = 0; c < cells.size(); ++c)
        for (std::uint32_t v : cells.corners(c))
            if (v >= n)
                throw Error("cell " + std::to_string(c) + " refers to point " + std::to_string(v) +
                            ", but there are only " + std::to_string(n) + " points");
    for (std::size_t c = 0; c < cells.size(); ++c)
        if (cells.types[c] == CellType::Polyhedron)
            if (auto problem = checkFaceStream(cells.faces(c), n))
                throw Error("cell " + std::to_string(c) + " (polyhedron): " + *problem);
    for (Field& f : fields) {
        f.stats = computeFieldStats(f.values);
        if (f.stats.nanCount + f.stats.infCount > 0)
            warnings.push_back("field '" + f.name + "': " + std::to_string(f.stats.nanCount) + " NaN and " +
                               std::to_string(f.stats.infCount) + " Inf values (ignored in ranges)");
    }
    m_spacing = computeSpacingStatistics ? computeSpacing(positions) : SpacingStats{};
    if (m_spacing.duplicates > 0)
        warnings.push_back(std::to_string(m_spacing.duplicates) + " points duplicate an earlier point exactly");
    if (!skippedCells.empty())
        warnings.push_back("skipped " + std::to_string(skippedCells.total()) +
                           " cells that Slabcast does not keep: " + skippedCells.describe());
}

std::size_t Volume::memoryBytes() const {
    std::size_t bytes = positions.capacity() * sizeof(glm::vec3) + cells.memoryBytes();
    for (const Field& f : fields)
        bytes += f.values.capacity() * sizeof(float) +
                 (f.stats.linearHistogram.capacity() + f.stats.logHistogram.capacity()) * sizeof(std::uint64_t);
    return bytes;
}

std::size_t defaultFieldIndex(const Volume& volume) {
    if (volume.fields.empty()) throw RangeError("the data has no point field");
    for (std::size_t i = 0; i < volume.fields.size(); ++i)
        if (!volume.fields[i].stats.isConstant()) return i;
    return 0;
}

void convertCellDataToPoints(Volume& volume, std::span<const glm::dvec3> points, const Cells& cells,
                             std::span<const CellArray> cellFields) {
    const std::size_t n = cells.size();
    for (const CellArray& a : cellFields)
        if (a.values.size() != n * static_cast<std::size_t>(a.components))
            throw Error("cell array '" + a.name + "' has " + std::to_string(a.values.size()) +
                        " values, expected " + std::to_string(n) + " cells x " + std::to_string(a.components));
    volume.setPositions(n, [&](std::size_t c) {
        glm::dvec3 sum(0.0);
        auto corners = cells.corners(c);
        for (std::uint32_t v : corners) {
            if (v >= points.size())
                throw Error("cell " + std::to_string(c) + " refers to point " + std::to_string(v) +
                            ", but there are only " + std::to_string(points.size()) + " points");
            sum += points[v];
        }
        return corners.empty() ? sum : sum / static_cast<double>(corners.size());
    });
    volume.fields.clear();
    volume.cells.clear();
    for (const CellArray& a : cellFields) volume.addArray(a.name, a.components, a.values);
}

// ---- Nearest-neighbour spacing -----------------------------------------------------------------------
// A kd-tree over the distinct points, built with nth_element; each query descends to the nearest leaf and
// then backtracks. Exact, O(n log n) expected, no CGAL (it is only statistics). Duplicates are merged before
// the tree is built: with them in it, a query from a point of k coincident ones found nothing closer than
// distance 0 to prune with and visited all k (issue 20: 80,000 identical points took 10 s, and a PLOT3D
// grid with one flipped bit, whose huge coordinate collapsed the others in float, 22-39 s).

namespace {

struct KdTree {
    std::span<const glm::vec3> pts;
    std::vector<std::uint32_t> index;
    static constexpr std::size_t kLeaf = 8;

    KdTree(std::span<const glm::vec3> p, std::vector<std::uint32_t> ids) : pts(p), index(std::move(ids)) {
        build(0, index.size(), 0);
    }

    void build(std::size_t lo, std::size_t hi, int depth) {
        if (hi - lo <= kLeaf) return;
        const int axis = depth % 3;
        const std::size_t mid = (lo + hi) / 2;
        std::nth_element(index.begin() + lo, index.begin() + mid, index.begin() + hi,
                         [&](std::uint32_t a, std::uint32_t b) { return pts[a][axis] < pts[b][axis]; });
        build(lo, mid, depth + 1);
        build(mid + 1, hi, depth + 1);
    }

    // Nearest point with distance > 0 to q (the tree holds each position once, q's own included).
    void nearest(const glm::vec3& q, std::size_t lo, std::size_t hi, int depth, float& best2) const {
        if (hi - lo <= kLeaf) {
            for (std::size_t i = lo; i < hi; ++i) {
                const glm::vec3 d = pts[index[i]] - q;
                const float d2 = glm::dot(d, d);
                if (d2 > 0.0f && d2 < best2) best2 = d2;
            }
            return;
        }
        const int axis = depth % 3;
        const std::size_t mid = (lo + hi) / 2;
        const glm::vec3& m = pts[index[mid]];
        const glm::vec3 d = m - q;
        const float d2 = glm::dot(d, d);
        if (d2 > 0.0f && d2 < best2) best2 = d2;
        const float delta = q[axis] - m[axis];
        const bool leftFirst = delta < 0.0f;
        if (leftFirst) nearest(q, lo, mid, depth + 1, best2);
        else nearest(q, mid + 1, hi, depth + 1, best2);
        if (delta * delta < best2) {
            if (leftFirst) nearest(q, mid + 1, hi, depth + 1, best2);
            else nearest(q, lo, mid, depth + 1, best2);
        }
    }
};

// For every point, the first point (in index order) at its exact position; the duplicates counted.
std::vector<std::uint32_t> firstAtPosition(std::span<const glm::vec3> positions, std::size_t& duplicates) {
    std::vector<std::uint32_t> order(positions.size());
    std::iota(order.begin(), order.end(), 0u);
    auto less = [&](std::uint32_t a, std::uint32_t b) {
        const glm::vec3 &p = positions[a], &q = positions[b];
        if (p.x != q.x) return p.x < q.x;
        if (p.y != q.y) return p.y < q.y;
        if (p.z != q.z) return p.z < q.z;
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<std::uint32_t> first(positions.size());
    duplicates = 0;
    for (std::size_t i = 0; i < order.size(); ++i) {
        if (i > 0 && positions[order[i]] == positions[order[i - 1]]) {
            first[order[i]] = first[order[i - 1]];
            ++duplicates;
        } else {
            first[order[i]] = order[i];
        }
    }
    return first;
}

} // namespace

SpacingStats computeSpacing(std::span<const glm::vec3> positions, std::size_t maxSamples) {
    SpacingStats s;
    if (positions.size() < 2) return s;
    const std::vector<std::uint32_t> first = firstAtPosition(positions, s.duplicates);
    std::vector<std::uint32_t> distinct;
    distinct.reserve(positions.size() - s.duplicates);
    for (std::uint32_t i = 0; i < first.size(); ++i)
        if (first[i] == i) distinct.push_back(i);
    if (distinct.size() < 2) return s; // every point at one position: no spacing
    const KdTree tree(positions, distinct);

    std::vector<std::uint32_t> samples;
    if (positions.size() <= maxSamples) {
        samples.resize(positions.size());
        std::iota(samples.begin(), samples.end(), 0u);
    } else {
        std::mt19937 rng(12345);
        samples.resize(maxSamples);
        for (auto& i : samples) i = static_cast<std::uint32_t>(rng() % positions.size());
    }
    // Every point counts (a duplicate's distance is its position's), each position is searched once.
    std::vector<float> nearestOf(positions.size(), -1.0f);
    std::vector<float> dist;
    dist.reserve(samples.size());
    for (std::uint32_t i : samples) {
        float& known = nearestOf[first[i]];
        if (known < 0.0f) {
            float best2 = std::numeric_limits<float>::infinity();
            tree.nearest(positions[first[i]], 0, tree.index.size(), 0, best2);
            known = std::isfinite(best2) ? std::sqrt(best2) : std::numeric_limits<float>::infinity();
        }
        if (std::isfinite(known)) dist.push_back(known);
    }
    if (dist.empty()) return s;
    s.sampled = dist.size();
    auto mid = dist.begin() + dist.size() / 2;
    std::nth_element(dist.begin(), mid, dist.end());
    s.median = *mid;
    auto [mn, mx] = std::minmax_element(dist.begin(), dist.end());
    s.min = *mn;
    s.max = *mx;
    return s;
}

} // namespace slabcast
