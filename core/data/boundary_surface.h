// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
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
        ConcaveHull, ///< the points' alpha shape (concaveHullOfPoints), opt-in: keeps a cloud's voids and notches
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
    /// Source::ConcaveHull: the alpha it was built with (a squared radius, data units squared); 0 when unknown
    /// (a surface read from a .slabh file, which does not keep it).
    double alpha = 0.0;

    std::size_t triangleCount() const { return triangles.size() / 3; }
    bool empty() const { return triangles.empty(); }
    /// The occupancy can use it: it has triangles, or it says that the data span no volume.
    bool usable() const { return !triangles.empty() || source == Source::NoVolume; }
};

/// What the occupancy uses, for messages and file attributes (slabcast.occupancy): "the boundary of the cells,
/// 1,234 triangles", "the convex hull of the points, 56 triangles", "the concave hull of the points (alpha
/// 0.12), 789 triangles", "none: the points span no volume", or "off" for null or a surface that is not usable()
/// (a concave hull whose alpha leaves no tetrahedron inside).
std::string occupancyDescription(const BoundarySurface* surface);

/// "none", "cells", "convex hull", "no volume", "concave hull".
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

/// The concave hull of `volume`'s finite points: the boundary of CGAL's regularized 3D alpha shape, the union
/// of the Delaunay tetrahedra whose circumradius is at most sqrt(`alpha`) (alpha is a squared radius, in data
/// units squared, as CGAL's; relative positions: the volume's origin does not matter). Keeps a cloud's voids,
/// notches and separate parts that the convex hull fills; points farther than that from all others are left
/// outside. A huge alpha gives the convex hull. Source::ConcaveHull, with no triangles (not usable()) when
/// alpha is below every tetrahedron's; Source::NoVolume as convexHullOfPoints for points that span no volume.
/// The surface's edges each lie on an even number of triangles (two, where the solid is a manifold there).
/// Throws RangeError for an alpha that is not positive and finite, Error (naming both figures) when the
/// triangulation (about 1.8 KB a point) does not fit in the available memory. O(n log n) expected (7 s for
/// 300,000 points).
BoundarySurface concaveHullOfPoints(const Volume& volume, double alpha);

/// The default alpha radius in median nearest-neighbour spacings for a cloud of `points` points:
/// 1.4 x cbrt(ln(points) / ln 2): 3.1 for 2,000 points, 3.5 for 50,000, 3.8 for 10^6. The alpha ball must be
/// wider than the largest empty ball between the points, or the hull gets holes and cavities; in a uniform
/// random (Poisson) cloud that ball grows with the point count as cbrt(ln n / ln 2) median spacings. Measured
/// (tests/core/boundary_surface_test.cpp, Issue17DefaultConcaveAlpha*): uniform random clouds of 2,000,
/// 20,000 and 50,000 points first give one closed 2-manifold sphere at 2.7, 2.8 and 3.3 spacings, 1.15-1.3
/// times that law; 1.4 leaves a margin. Regular clouds (lattices, cell centres) need less; voids and notches
/// narrower than about twice the radius are filled.
double concaveAlphaSpacings(std::size_t points);

/// The alpha concaveHullOfPoints uses by default: the square of the larger of concaveAlphaSpacings(points) x
/// the median and 1.2 x the largest nearest-neighbour distance, from volume.spacing() (computed here when the
/// volume was finalized without it). The second keeps the most isolated point inside, so that data whose
/// spacing varies (AMR: the median is the refined regions') keeps its sparse regions; an outlier far from all
/// others makes the hull convex. 0 when the volume has fewer than two distinct points.
double defaultConcaveAlpha(const Volume& volume);

/// The surface the occupancy uses: the cells' boundary when the volume has cells, else the points' convex hull.
BoundarySurface boundaryOf(const Volume& volume);

/// Which boundary surface the occupancy uses (issue 17): what `slabcast-cli --surface`, a session's
/// `render.surface` / `render.surfaceAlpha` and the workbench's View > Data shape choose.
struct SurfaceChoice {
    enum class Kind : std::uint8_t {
        Auto,    ///< boundaryOf: the cells' boundary, else the points' convex hull (a .slabh: the surface it stores)
        Convex,  ///< convexHullOfPoints, even for data with cells
        Concave, ///< concaveHullOfPoints
    };
    Kind kind = Kind::Auto;
    std::optional<double> alpha; ///< Concave only: a squared radius, data units squared; nullopt: defaultConcaveAlpha

    bool operator==(const SurfaceChoice&) const = default;
    /// Throws RangeError for an alpha that is not positive and finite, or an alpha with a kind other than Concave.
    void validate() const;
};

/// "auto", "convex", "concave": the names the CLI and sessions use.
std::string_view surfaceKindName(SurfaceChoice::Kind kind);
/// The kind of one of surfaceKindName's names; nullopt for anything else (case-sensitive).
std::optional<SurfaceChoice::Kind> surfaceKindFromName(std::string_view name);

/// The boundary surface `choice` gives `volume`: Auto boundaryOf; Convex convexHullOfPoints; Concave
/// concaveHullOfPoints with the choice's alpha or defaultConcaveAlpha (the convex hull, Source::NoVolume, when
/// the volume has fewer than two distinct points). A concave hull may come back not usable() (alpha below every
/// tetrahedron's): the caller says so. Throws RangeError for an invalid choice, Error when the surface does not
/// fit in memory.
BoundarySurface boundaryFor(const Volume& volume, const SurfaceChoice& choice);

} // namespace slabcast
