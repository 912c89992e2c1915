// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace slabcast {

/// The finite cells of a 3D Delaunay triangulation, as indices into the input points.
struct Tetrahedra {
    /// Every cell is positively oriented: (p1 - p0) . ((p2 - p0) x (p3 - p0)) > 0, decided exactly.
    std::vector<std::array<std::uint32_t, 4>> cells;
    /// Input points whose position equals another input point's exactly. Each set of equal points is
    /// represented by its lowest index; the others belong to no cell.
    std::size_t duplicatePoints = 0;
    /// Dimension of the triangulation of the distinct points: -1 (no points), 0 (one distinct point),
    /// 1 (collinear), 2 (coplanar) or 3. Cells exist only for 3.
    int dimension = -1;
};

/// Vertex adjacency in compressed rows: the neighbours of point i are
/// neighbours[offsets[i] .. offsets[i+1]), sorted ascending. offsets has pointCount + 1 entries.
struct Adjacency {
    std::vector<std::uint32_t> offsets{0};
    std::vector<std::uint32_t> neighbours;
    std::size_t duplicatePoints = 0; ///< as in Tetrahedra; duplicates have no neighbours
    int dimension = -1;              ///< as in Tetrahedra

    std::size_t pointCount() const { return offsets.size() - 1; }
    std::size_t degree(std::size_t point) const { return offsets[point + 1] - offsets[point]; }
    std::span<const std::uint32_t> neighboursOf(std::size_t point) const {
        return {neighbours.data() + offsets[point], neighbours.data() + offsets[point + 1]};
    }
    /// Number of undirected edges (each is stored in both directions).
    std::size_t edgeCount() const { return neighbours.size() / 2; }
};

/// 3D Delaunay tetrahedralisation of `points` (CGAL, exact predicates, sequential). Degenerate input
/// (fewer than 4 distinct points, all coplanar, collinear or equal) gives no cells, never an error.
/// Throws RangeError for a NaN or infinite coordinate (naming the point) or more than 2^32 - 1 points.
/// About 0.7 s per 100K points on one core.
Tetrahedra delaunayTetrahedra(std::span<const glm::vec3> points);

/// The edges of the 3D Delaunay triangulation of `points` as a symmetric adjacency without self loops,
/// for the hierarchy builder. For coplanar or collinear input it returns the edges of the 2D or 1D
/// Delaunay triangulation instead, so that no point is left isolated (except duplicates and the single
/// point of an all-equal input). Throws as delaunayTetrahedra.
Adjacency delaunayAdjacency(std::span<const glm::vec3> points);

/// As above with CGAL's parallel insertion on `threads` threads (oneTBB) for 100,000 points or more; fewer
/// points, threads <= 1 or degenerate input take the sequential path. The triangulation is the same for
/// points in general position; where several Delaunay triangulations exist (cospherical points, as on
/// structured grids) the parallel one may pick another, so it is not deterministic there. Expects distinct
/// points (the hierarchy merges duplicates first): duplicates' info is then arbitrary.
Adjacency delaunayAdjacency(std::span<const glm::vec3> points, int threads);

/// Builds the adjacency of the edges of tetrahedra over `pointCount` points (6 per cell; shared edges
/// once). Cells must refer to points below pointCount (throws RangeError otherwise).
Adjacency adjacencyFromTetrahedra(std::span<const std::array<std::uint32_t, 4>> cells, std::size_t pointCount);

} // namespace slabcast
