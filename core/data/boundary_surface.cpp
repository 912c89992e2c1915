// SPDX-License-Identifier: BSD-3-Clause
#include "data/boundary_surface.h"

#include "data/volume_summary.h"

#include "data/memory_budget.h"
#include "data/volume.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <span>

namespace slabcast {

namespace {

/// One face of a cell type: its corners (local indices) in cyclic order.
struct FaceTemplate {
    int count;
    std::array<int, 4> corner;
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

std::span<const FaceTemplate> facesOf(CellType type) {
    switch (type) {
    case CellType::Tetra: return kTetraFaces;
    case CellType::Hexahedron: return kHexahedronFaces;
    case CellType::Voxel: return kVoxelFaces;
    case CellType::Wedge: return kWedgeFaces;
    case CellType::Pyramid: return kPyramidFaces;
    }
    return {};
}

constexpr std::uint32_t kNone = 0xffffffffu;
using Key = std::array<std::uint32_t, 4>; ///< a face's distinct corners, ascending, padded with kNone

/// A face's distinct corners in cyclic order (a repeated corner dropped); returns how many (0 to 4).
int distinctCorners(std::span<const std::uint32_t> corners, const FaceTemplate& face, std::array<std::uint32_t, 4>& out) {
    int n = 0;
    for (int k = 0; k < face.count; ++k) {
        const std::uint32_t c = corners[std::size_t(face.corner[std::size_t(k)])];
        if (std::find(out.begin(), out.begin() + n, c) == out.begin() + n) out[std::size_t(n++)] = c;
    }
    return n;
}

struct FaceRecord {
    Key key;
    std::uint32_t cell;
    std::uint8_t face;
};

} // namespace

std::string occupancyDescription(const BoundarySurface* surface) {
    if (!surface || !surface->usable()) return "off";
    const std::string triangles = withThousands(surface->triangleCount()) + " triangles";
    switch (surface->source) {
    case BoundarySurface::Source::Cells: return "the boundary of the cells, " + triangles;
    case BoundarySurface::Source::ConvexHull: return "the convex hull of the points, " + triangles;
    case BoundarySurface::Source::NoVolume: return "none: the points span no volume (nothing is drawn)";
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
    }
    return "none";
}

BoundarySurface boundaryOfCells(const Volume& volume) {
    BoundarySurface out;
    const Cells& cells = volume.cells;
    if (cells.empty()) return out;

    // Cells with the same corners as an earlier one are left out: their faces would pair with the original's
    // and hide both from the surface.
    requireMemory(saturatingMultiply(cells.size(), sizeof(std::array<std::uint32_t, 8>) + 5),
                  "for the boundary of " + formatCount(cells.size()) + " cells");
    std::vector<std::array<std::uint32_t, 8>> cellKeys(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
        cellKeys[i].fill(kNone);
        const auto corners = cells.corners(i);
        std::copy_n(corners.begin(), std::min<std::size_t>(corners.size(), 8), cellKeys[i].begin());
        std::sort(cellKeys[i].begin(), cellKeys[i].end());
    }
    std::vector<std::uint32_t> order(cells.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return cellKeys[a] < cellKeys[b]; });
    std::vector<bool> keep(cells.size(), true);
    for (std::size_t k = 1; k < order.size(); ++k)
        if (cellKeys[order[k]] == cellKeys[order[k - 1]] && cells.types[order[k]] == cells.types[order[k - 1]]) {
            keep[order[k]] = false;
            ++out.duplicateCells;
        }
    cellKeys = {};
    order = {};

    std::vector<FaceRecord> faces;
    std::size_t total = 0;
    for (std::size_t i = 0; i < cells.size(); ++i)
        if (keep[i]) total += facesOf(cells.types[i]).size();
    requireMemory(saturatingMultiply(total, sizeof(FaceRecord)),
                  "for the boundary of " + formatCount(cells.size()) + " cells");
    faces.reserve(total);
    for (std::size_t i = 0; i < cells.size(); ++i) {
        if (!keep[i]) continue;
        const auto corners = cells.corners(i);
        const auto templates = facesOf(cells.types[i]);
        for (std::size_t f = 0; f < templates.size(); ++f) {
            std::array<std::uint32_t, 4> distinct{};
            const int n = distinctCorners(corners, templates[f], distinct);
            if (n < 3) { // a collapsed face bounds nothing
                ++out.degenerateFaces;
                continue;
            }
            if (n == 3) distinct[3] = kNone; // sorts last
            std::sort(distinct.begin(), distinct.end());
            faces.push_back({distinct, std::uint32_t(i), std::uint8_t(f)});
        }
    }
    std::sort(faces.begin(), faces.end(), [](const FaceRecord& a, const FaceRecord& b) {
        return a.key != b.key ? a.key < b.key : a.cell < b.cell;
    });

    // A face that an odd number of cells share bounds the data (one: the boundary; two: inside).
    for (std::size_t begin = 0; begin < faces.size();) {
        std::size_t end = begin + 1;
        while (end < faces.size() && faces[end].key == faces[begin].key) ++end;
        if ((end - begin) % 2 == 1) {
            const FaceRecord& r = faces[begin];
            std::array<std::uint32_t, 4> c{};
            const int n = distinctCorners(cells.corners(r.cell), facesOf(cells.types[r.cell])[r.face], c);
            out.triangles.insert(out.triangles.end(), {c[0], c[1], c[2]});
            if (n == 4) {
                out.triangles.insert(out.triangles.end(), {c[0], c[2], c[3]});
                ++out.quadFaces;
            }
        }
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

} // namespace slabcast
