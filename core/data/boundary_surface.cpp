// SPDX-License-Identifier: BSD-3-Clause
#include "data/boundary_surface.h"

#include "data/volume_summary.h"

#include "data/error.h"
#include "data/memory_budget.h"
#include "data/volume.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <span>
#include <sstream>

namespace slabcast {

namespace {

/// One face of a cell type: its corners (local indices) in cyclic order.
struct FaceTemplate {
    int count;
    std::array<int, 6> corner;
};

// VTK's corner orders (vtkCellType.h, the cells' documentation); every face in cyclic order.
constexpr FaceTemplate kTetraFaces[] = {{3, {0, 1, 3}}, {3, {1, 2, 3}}, {3, {2, 0, 3}}, {3, {0, 2, 1}}};
constexpr FaceTemplate kHexahedronFaces[] = {{4, {0, 4, 7, 3}}, {4, {1, 2, 6, 5}}, {4, {0, 1, 5, 4}},
                                             {4, {3, 7, 6, 2}}, {4, {0, 3, 2, 1}}, {4, {4, 5, 6, 7}}};
// A voxel's corners are in x fastest, then y, then z order (VTK_VOXEL), not around its faces.
constexpr FaceTemplate kVoxelFaces[] = {{4, {0, 2, 6, 4}}, {4, {1, 5, 7, 3}}, {4, {0, 4, 5, 1}},
                                        {4, {2, 3, 7, 6}}, {4, {0, 1, 3, 2}}, {4, {4, 6, 7, 5}}};
constexpr FaceTemplate kWedgeFaces[] = {
    {3, {0, 1, 2}}, {3, {3, 5, 4}}, {4, {0, 3, 4, 1}}, {4, {1, 4, 5, 2}}, {4, {2, 5, 3, 0}}};
constexpr FaceTemplate kPyramidFaces[] = {
    {4, {0, 3, 2, 1}}, {3, {0, 1, 4}}, {3, {1, 2, 4}}, {3, {2, 3, 4}}, {3, {3, 0, 4}}};
// Prisms: the two rings, then one quadrilateral per ring edge (corner i + n above corner i).
constexpr FaceTemplate kPentagonalPrismFaces[] = {
    {5, {0, 4, 3, 2, 1}}, {5, {5, 6, 7, 8, 9}}, {4, {0, 1, 6, 5}}, {4, {1, 2, 7, 6}},
    {4, {2, 3, 8, 7}},    {4, {3, 4, 9, 8}},    {4, {4, 0, 5, 9}}};
constexpr FaceTemplate kHexagonalPrismFaces[] = {
    {6, {0, 5, 4, 3, 2, 1}}, {6, {6, 7, 8, 9, 10, 11}}, {4, {0, 1, 7, 6}}, {4, {1, 2, 8, 7}},
    {4, {2, 3, 9, 8}},       {4, {3, 4, 10, 9}},        {4, {4, 5, 11, 10}}, {4, {5, 0, 6, 11}}};

std::span<const FaceTemplate> facesOf(CellType type) {
    switch (type) {
    case CellType::Tetra: return kTetraFaces;
    case CellType::Hexahedron: return kHexahedronFaces;
    case CellType::Voxel: return kVoxelFaces;
    case CellType::Wedge: return kWedgeFaces;
    case CellType::Pyramid: return kPyramidFaces;
    case CellType::PentagonalPrism: return kPentagonalPrismFaces;
    case CellType::HexagonalPrism: return kHexagonalPrismFaces;
    case CellType::Polyhedron: return {}; // its faces are its own (Cells::faces)
    }
    return {};
}

constexpr std::uint32_t kNone = 0xffffffffu;
using Key = std::array<std::uint32_t, 4>; ///< a face's distinct corners, ascending, padded with kNone

/// The distinct corners of a face in cyclic order (a repeated corner dropped), into `out`.
void distinctCorners(std::span<const std::uint32_t> face, std::vector<std::uint32_t>& out) {
    out.clear();
    for (std::uint32_t c : face)
        if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
}

/// Calls `visit(locator, corners)` for every face of cell `cell`, corners as point indices in cyclic order.
/// `locator` finds the face again (faceCorners): a template index, or the face's offset in a polyhedron's
/// face stream.
template <class Visit> void forEachCellFace(const Cells& cells, std::size_t cell, Visit&& visit) {
    if (cells.types[cell] == CellType::Polyhedron) {
        const auto stream = cells.faces(cell);
        for (std::size_t k = 0; k < stream.size(); k += 1 + stream[k])
            visit(std::uint32_t(k), stream.subspan(k + 1, stream[k]));
        return;
    }
    const auto corners = cells.corners(cell);
    const auto templates = facesOf(cells.types[cell]);
    std::array<std::uint32_t, 6> global{};
    for (std::size_t f = 0; f < templates.size(); ++f) {
        for (int k = 0; k < templates[f].count; ++k)
            global[std::size_t(k)] = corners[std::size_t(templates[f].corner[std::size_t(k)])];
        visit(std::uint32_t(f), std::span<const std::uint32_t>(global.data(), std::size_t(templates[f].count)));
    }
}

/// The face of `cell` that `locator` names (see forEachCellFace), its distinct corners in cyclic order.
void faceCorners(const Cells& cells, std::uint32_t cell, std::uint32_t locator, std::vector<std::uint32_t>& out) {
    if (cells.types[cell] == CellType::Polyhedron) {
        const auto stream = cells.faces(cell);
        distinctCorners(stream.subspan(locator + 1, stream[locator]), out);
        return;
    }
    const FaceTemplate& t = facesOf(cells.types[cell])[locator];
    const auto corners = cells.corners(cell);
    std::array<std::uint32_t, 6> global{};
    for (int k = 0; k < t.count; ++k) global[std::size_t(k)] = corners[std::size_t(t.corner[std::size_t(k)])];
    distinctCorners(std::span<const std::uint32_t>(global.data(), std::size_t(t.count)), out);
}

/// A face of at most four distinct corners, keyed by them.
struct FaceRecord {
    Key key;
    std::uint32_t cell;
    std::uint32_t face; ///< locator
};

/// A face of more than four distinct corners (prism rings, polyhedra's faces): its sorted corners are
/// bigKeys[keyBegin .. keyBegin + count).
struct BigFaceRecord {
    std::uint64_t keyBegin;
    std::uint32_t count;
    std::uint32_t cell;
    std::uint32_t face; ///< locator
};

} // namespace

std::string occupancyDescription(const BoundarySurface* surface) {
    if (!surface || !surface->usable()) return "off";
    const std::string triangles = withThousands(surface->triangleCount()) + " triangles";
    switch (surface->source) {
    case BoundarySurface::Source::Cells: return "the boundary of the cells, " + triangles;
    case BoundarySurface::Source::ConvexHull: return "the convex hull of the points, " + triangles;
    case BoundarySurface::Source::NoVolume: return "none: the points span no volume (nothing is drawn)";
    case BoundarySurface::Source::ConcaveHull: {
        if (surface->alpha <= 0.0) return "the concave hull of the points, " + triangles;
        std::ostringstream alpha;
        alpha << std::setprecision(3) << surface->alpha;
        return "the concave hull of the points (alpha " + alpha.str() + "), " + triangles;
    }
    case BoundarySurface::Source::None: break;
    }
    return "off";
}

std::string_view boundarySourceName(BoundarySurface::Source source) {
    switch (source) {
    case BoundarySurface::Source::None: return "none";
    case BoundarySurface::Source::Cells: return "cells";
    case BoundarySurface::Source::ConvexHull: return "convex hull";
    case BoundarySurface::Source::NoVolume: return "no volume";
    case BoundarySurface::Source::ConcaveHull: return "concave hull";
    }
    return "none";
}

BoundarySurface boundaryOfCells(const Volume& volume) {
    BoundarySurface out;
    const Cells& cells = volume.cells;
    if (cells.empty()) return out;
    const std::string what = "for the boundary of " + formatCount(cells.size()) + " cells";

    // Cells with the same corners as an earlier one are left out: their faces would pair with the original's
    // and hide both from the surface. Cells are compared by their sorted corners (all of them: a polyhedron
    // or a hexagonal prism has more than 8).
    requireMemory(saturatingAdd(saturatingMultiply(cells.connectivity.size(), sizeof(std::uint32_t)),
                                saturatingMultiply(cells.size(), sizeof(std::uint32_t) + 1)),
                  what);
    std::vector<std::uint32_t> sortedCorners(cells.connectivity);
    for (std::size_t i = 0; i < cells.size(); ++i)
        std::sort(sortedCorners.begin() + std::ptrdiff_t(cells.offsets[i]),
                  sortedCorners.begin() + std::ptrdiff_t(cells.offsets[i + 1]));
    const auto cellKey = [&](std::uint32_t c) {
        return std::span<const std::uint32_t>(sortedCorners.data() + cells.offsets[c],
                                              sortedCorners.data() + cells.offsets[c + 1]);
    };
    const auto keyLess = [&](std::uint32_t a, std::uint32_t b) {
        const auto ka = cellKey(a), kb = cellKey(b);
        return std::lexicographical_compare(ka.begin(), ka.end(), kb.begin(), kb.end());
    };
    std::vector<std::uint32_t> order(cells.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), keyLess);
    std::vector<bool> keep(cells.size(), true);
    for (std::size_t k = 1; k < order.size(); ++k) {
        const auto a = cellKey(order[k]), b = cellKey(order[k - 1]);
        if (cells.types[order[k]] == cells.types[order[k - 1]] && std::equal(a.begin(), a.end(), b.begin(), b.end())) {
            keep[order[k]] = false;
            ++out.duplicateCells;
        }
    }
    sortedCorners = {};
    order = {};

    std::size_t total = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        if (!keep[i]) continue;
        if (cells.types[i] != CellType::Polyhedron) {
            total += facesOf(cells.types[i]).size();
            continue;
        }
        if (cells.faces(i).size() > 0xffffffffu)
            throw Error("cell " + std::to_string(i) + " (polyhedron) has a face stream of " +
                        formatCount(cells.faces(i).size()) + " values, more than 2^32 - 1");
        forEachFace(cells.faces(i), [&](std::span<const std::uint32_t>) { ++total; });
    }
    requireMemory(saturatingMultiply(total, sizeof(FaceRecord)), what);
    std::vector<FaceRecord> faces;
    std::vector<BigFaceRecord> bigFaces;
    std::vector<std::uint32_t> bigKeys;
    faces.reserve(total);
    std::vector<std::uint32_t> distinct;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        if (!keep[i]) continue;
        forEachCellFace(cells, i, [&](std::uint32_t locator, std::span<const std::uint32_t> corners) {
            distinctCorners(corners, distinct);
            if (distinct.size() < 3) { // a collapsed face bounds nothing
                ++out.degenerateFaces;
                return;
            }
            std::sort(distinct.begin(), distinct.end());
            if (distinct.size() > 4) {
                bigFaces.push_back({bigKeys.size(), std::uint32_t(distinct.size()), std::uint32_t(i), locator});
                bigKeys.insert(bigKeys.end(), distinct.begin(), distinct.end());
                return;
            }
            Key key;
            key.fill(kNone); // a triangle's fourth slot sorts last
            std::copy(distinct.begin(), distinct.end(), key.begin());
            faces.push_back({key, std::uint32_t(i), locator});
        });
    }
    std::sort(faces.begin(), faces.end(), [](const FaceRecord& a, const FaceRecord& b) {
        return a.key != b.key ? a.key < b.key : a.cell < b.cell;
    });
    const auto bigKey = [&](const BigFaceRecord& r) {
        return std::span<const std::uint32_t>(bigKeys.data() + r.keyBegin, r.count);
    };
    std::sort(bigFaces.begin(), bigFaces.end(), [&](const BigFaceRecord& a, const BigFaceRecord& b) {
        const auto ka = bigKey(a), kb = bigKey(b);
        if (!std::equal(ka.begin(), ka.end(), kb.begin(), kb.end()))
            return std::lexicographical_compare(ka.begin(), ka.end(), kb.begin(), kb.end());
        return a.cell < b.cell;
    });

    // A face that an odd number of cells share bounds the data (one: the boundary; two: inside). Faces of
    // more than three corners are fanned from their first corner (convex faces, as cells' faces are).
    std::vector<std::uint32_t> c;
    const auto emit = [&](std::uint32_t cell, std::uint32_t locator) {
        faceCorners(cells, cell, locator, c);
        for (std::size_t k = 1; k + 1 < c.size(); ++k) out.triangles.insert(out.triangles.end(), {c[0], c[k], c[k + 1]});
        if (c.size() == 4) ++out.quadFaces;
        if (c.size() > 4) ++out.polygonFaces;
    };
    for (std::size_t begin = 0; begin < faces.size();) {
        std::size_t end = begin + 1;
        while (end < faces.size() && faces[end].key == faces[begin].key) ++end;
        if ((end - begin) % 2 == 1) emit(faces[begin].cell, faces[begin].face);
        begin = end;
    }
    for (std::size_t begin = 0; begin < bigFaces.size();) {
        std::size_t end = begin + 1;
        const auto key = bigKey(bigFaces[begin]);
        while (end < bigFaces.size()) {
            const auto next = bigKey(bigFaces[end]);
            if (!std::equal(key.begin(), key.end(), next.begin(), next.end())) break;
            ++end;
        }
        if ((end - begin) % 2 == 1) emit(bigFaces[begin].cell, bigFaces[begin].face);
        begin = end;
    }
    // Only the points the surface uses, in ascending order: the triangles are renumbered.
    std::vector<std::uint32_t> used(out.triangles);
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    for (std::uint32_t& index : out.triangles)
        index = std::uint32_t(std::lower_bound(used.begin(), used.end(), index) - used.begin());
    out.origin = volume.origin;
    out.positions.reserve(used.size());
    for (std::uint32_t point : used) out.positions.push_back(volume.positions[point]);
    out.source = out.triangles.empty() ? BoundarySurface::Source::None : BoundarySurface::Source::Cells;
    return out;
}

BoundarySurface boundaryOf(const Volume& volume) {
    return volume.cells.empty() ? convexHullOfPoints(volume) : boundaryOfCells(volume);
}

void SurfaceChoice::validate() const {
    if (!alpha) return;
    std::ostringstream text;
    text << *alpha;
    if (kind != Kind::Concave)
        throw RangeError("a concave-hull alpha (" + text.str() + ") with surface " +
                         std::string(surfaceKindName(kind)) + ": alpha is for concave only");
    if (!(*alpha > 0.0) || !std::isfinite(*alpha))
        throw RangeError("concave-hull alpha " + text.str() +
                         " outside (0, inf) (a squared radius in data units, as CGAL's alpha shapes)");
}

std::string_view surfaceKindName(SurfaceChoice::Kind kind) {
    switch (kind) {
    case SurfaceChoice::Kind::Auto: return "auto";
    case SurfaceChoice::Kind::Convex: return "convex";
    case SurfaceChoice::Kind::Concave: return "concave";
    }
    return "auto";
}

std::optional<SurfaceChoice::Kind> surfaceKindFromName(std::string_view name) {
    for (SurfaceChoice::Kind kind : {SurfaceChoice::Kind::Auto, SurfaceChoice::Kind::Convex, SurfaceChoice::Kind::Concave})
        if (name == surfaceKindName(kind)) return kind;
    return std::nullopt;
}

BoundarySurface boundaryFor(const Volume& volume, const SurfaceChoice& choice) {
    choice.validate();
    switch (choice.kind) {
    case SurfaceChoice::Kind::Auto: return boundaryOf(volume);
    case SurfaceChoice::Kind::Convex: return convexHullOfPoints(volume);
    case SurfaceChoice::Kind::Concave: break;
    }
    const double alpha = choice.alpha ? *choice.alpha : defaultConcaveAlpha(volume);
    if (!(alpha > 0.0)) return convexHullOfPoints(volume); // fewer than two distinct points: spans no volume
    return concaveHullOfPoints(volume, alpha);
}

} // namespace slabcast
