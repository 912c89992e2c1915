// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

class Volume;

/// The surface that bounds a volume's data: where a ray enters and leaves it (issue 17). Computed once per data
/// set and kept for every hierarchy level, since coarsening the points does not change the domain.
struct BoundarySurface {
    /// How the surface was found.
    enum class Source : std::uint8_t {
        None,  ///< no surface: fewer than one cell, or a point cloud without volume
        Cells,      ///< the faces that belong to exactly one volume cell
        ConvexHull, ///< the convex hull of the points (a point cloud: the domain of its 3D Delaunay)
        /// A point cloud that spans no volume (coplanar, collinear or fewer than four points): no triangles,
        /// and nothing is inside, as for the exact reference (its 3D Delaunay has no tetrahedra).
        NoVolume,
    };
    Source source = Source::None;
    /// The surface's vertices (the data points it uses, in ascending order of their index in the volume),
    /// relative to `origin` (the volume's), so that the surface serves every hierarchy level as it is.
    glm::dvec3 origin{0.0};
    std::vector<glm::vec3> positions;
    /// Three indices into `positions` per triangle. Faces of more corners (quadrilaterals, prisms' rings,
    /// polyhedra's faces) are fanned from their first corner: a quadrilateral is split along a diagonal.
    /// Orientation is not consistent (a ray's entries and exits are told apart by their order along the ray,
    /// not by the faces' normals).
    std::vector<std::uint32_t> triangles;
    std::size_t quadFaces = 0;       ///< boundary faces that were quadrilaterals (each gave two triangles)
    std::size_t polygonFaces = 0;    ///< boundary faces of 5 or more corners, fanned (not kept in .slabh files)
    std::size_t duplicateCells = 0;  ///< cells with the same corners as an earlier cell, counted once
    std::size_t degenerateFaces = 0; ///< cell faces with fewer than three distinct corners, left out

    std::size_t triangleCount() const { return triangles.size() / 3; }
    bool empty() const { return triangles.empty(); }
    /// The occupancy can use it: it has triangles, or it says that the data span no volume.
    bool usable() const { return !triangles.empty() || source == Source::NoVolume; }
};

/// What the occupancy uses, for messages and file attributes (slabcast.occupancy): "the boundary of the cells,
/// 1,234 triangles", "the convex hull of the points, 56 triangles", "none: the points span no volume", or "off"
/// for null or a surface that is not usable().
std::string occupancyDescription(const BoundarySurface* surface);

/// "none", "cells", "convex hull", "no volume".
std::string_view boundarySourceName(BoundarySurface::Source source);

/// The boundary of `volume`'s cells: every face (with VTK's corner order per cell type; a polyhedron's faces as
/// the file gives them) that no other cell shares. Faces are matched by their set of corner indices, so a face shared by two cells counts once whatever
/// its corners' order or a quadrilateral's diagonal; a corner repeated within a face (collapsed cells, common
/// in meshing tools' output) is dropped, so a collapsed quadrilateral matches its neighbour's triangle. A
/// cell with the same corners as an earlier one is counted once (it would otherwise hide its own faces). A
/// non-conforming mesh (a large face against several small ones, AMR's hanging nodes) keeps both sides: the
/// surface then has coincident inner faces, where a ray leaves and re-enters at the same depth, which changes
/// no occupied length. Empty for a volume without cells. Runs in O(F log F) for F cell faces; throws Error
/// (naming both figures) when its 24 bytes per cell face (and a copy of the cells' corners) do not fit in the
/// available memory.
BoundarySurface boundaryOfCells(const Volume& volume);

/// The convex hull of `volume`'s points, for point clouds (CSV, Enzo leaf cells, cell-centred data): the domain
/// of their 3D Delaunay tetrahedra, which is what the exact reference renders. Source::NoVolume (no triangles,
/// nothing inside) for fewer than four points or points that are coplanar or collinear. CGAL's quickhull, exact predicates;
/// O(n log h) for h hull vertices.
BoundarySurface convexHullOfPoints(const Volume& volume);

/// The surface the occupancy uses: the cells' boundary when the volume has cells, else the points' convex hull.
BoundarySurface boundaryOf(const Volume& volume);

} // namespace slabcast
