// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec2.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <stop_token>
#include <vector>

namespace slabcast {

/// What bounds a slab's mesh (issue 3, stage 3).
enum class BoundaryMode {
    /// The bounding polygon's vertices are inserted and carry the value of the nearest data point of the
    /// slab (NaN when the slab has no data point).
    Nearest,
    /// The bounding polygon's vertices are inserted with a NaN value. Contract with the compositor: a NaN
    /// vertex value means zero opacity at that vertex, applied per vertex before interpolation (so the
    /// opacity fades linearly to zero towards the polygon); interpolating the NaN itself would blank
    /// every triangle touching the polygon.
    Transparent,
    /// No polygon: the mesh is the Delaunay triangulation of the slab's points, covering their convex hull.
    Hull,
};

/// The triangulated mesh of one slab, on the slab's mid-plane (view-space x, y).
struct SlabMesh {
    /// Data points first (all of them, in input order, including duplicates and skipped points), then the
    /// bounding polygon's vertices (none for BoundaryMode::Hull).
    std::vector<glm::vec2> positions;
    /// One scalar per position: the data values, then the polygon vertices' values (see BoundaryMode).
    std::vector<float> values;
    /// Three indices into positions per triangle, counter-clockwise (positive area). Only finite Delaunay
    /// faces. Positions that are exact duplicates of another, or have a non-finite coordinate, are not
    /// referenced.
    std::vector<std::uint32_t> triangles;
    /// Per polygon vertex, the index (into the data points) of the nearest data point whose value it carries
    /// in BoundaryMode::Nearest, or kNoPoint (Transparent, or no data point); empty for Hull. Lets a caller
    /// re-read the values of another field without re-meshing.
    std::vector<std::uint32_t> polygonNearest;
    static constexpr std::uint32_t kNoPoint = 0xffffffffu;
    /// Number of data points at the front of positions.
    std::size_t dataVertexCount = 0;
    /// Data points that equal an earlier-kept point exactly (the lowest index is the one referenced).
    std::size_t duplicatePoints = 0;
    /// Data points and polygon vertices left out because a coordinate is NaN or infinite.
    std::size_t skippedPoints = 0;

    std::size_t triangleCount() const { return triangles.size() / 3; }
    /// Structural invariants: positions, values sizes agree, dataVertexCount <= size, indices in range and
    /// a multiple of 3. Does not check the Delaunay property (see isDelaunay).
    bool isValid() const;
};

/// Delaunay-triangulates one slab's points (already projected to its mid-plane, view-space x, y) together
/// with its bounding `polygon` (from planeBoxPolygon, any orientation; ignored for BoundaryMode::Hull).
/// values[i] is the scalar of points[i]. CGAL 2D Delaunay triangulation, exact predicates, inexact
/// constructions, spatially sorted insertion. Degenerate input (no, one or two points, collinear points, all
/// duplicates) gives a valid mesh: the polygon alone, or no triangles; never an error. Points outside the
/// polygon are allowed (the mesh then covers the hull of both). Non-finite coordinates are skipped and
/// counted. Throws RangeError when values.size() != points.size() or when points and polygon together
/// exceed 2^32 - 1 vertices.
SlabMesh triangulateSlab(std::span<const glm::vec2> points, std::span<const float> values,
                         std::span<const glm::vec2> polygon, BoundaryMode mode);

/// As above, writing into `out` and keeping the capacity of its vectors, so that a worker re-meshing slabs
/// frame after frame does not allocate once its buffers have grown. Polls `stop` every few thousand
/// insertions: returns false, with `out` cleared, when a stop was requested; true otherwise. Throws as above
/// (out is then cleared).
bool triangulateSlab(std::span<const glm::vec2> points, std::span<const float> values,
                     std::span<const glm::vec2> polygon, BoundaryMode mode, SlabMesh& out,
                     std::stop_token stop = {});

// Temporal coherence (issue 9, "ideas beyond the paper"): re-meshing a slab whose points moved a little
// since its last mesh, keeping the slab's point assignment and order.

/// How repairSlabMesh produced its mesh.
enum class SlabRepair {
    /// The previous triangles were kept and repaired (edge flips, hull pockets filled, vertices around
    /// inverted triangles taken out and inserted again).
    Flipped,
    /// Fell back to triangulateSlab: too many previous triangles are no longer counter-clockwise with
    /// positive area (points crossed edges), or the local repair around them failed (see repairSlabMesh).
    FallbackInverted,
    /// Fell back: the previous boundary could not be made convex by gluing triangles onto it.
    FallbackHull,
    /// Fell back: nothing to repair -- a boundary mode other than Hull, a point count other than the previous
    /// mesh's, a previous mesh with skipped points or without triangles, a non-finite point, or a previous
    /// duplicate point that no longer coincides with the point it duplicated.
    FallbackUnsupported,
    /// A stop was requested: `mesh` is cleared (as triangulateSlab does).
    Stopped,
};

/// What repairSlabMesh did, for benchmarks and tests.
struct SlabRepairStats {
    SlabRepair outcome = SlabRepair::Flipped;
    std::size_t flips = 0;          ///< Lawson edge flips
    std::size_t inCircleTests = 0;  ///< exact in-circle tests
    std::size_t hullTriangles = 0;  ///< triangles glued onto boundary vertices that became reflex
    std::size_t invertedTriangles = 0; ///< previous triangles no longer counter-clockwise
    std::size_t reinserted = 0;     ///< vertices taken out around inverted triangles and inserted again
};

/// Re-meshes a slab whose points moved: `mesh` is the slab's previous mesh (BoundaryMode::Hull, from
/// triangulateSlab, triangulateSlabInOrder or this function) and `points` the same points, in the same
/// order, at their new positions (the slab's point assignment is kept across frames). The previous
/// triangles are kept and repaired, all with exact predicates: a vertex of each triangle that is no
/// longer counter-clockwise with positive area is taken out (its star re-triangulated at the previous
/// positions) until none is left, boundary vertices that became reflex get triangles glued onto them
/// until the boundary is convex, Lawson edge flips restore the Delaunay property, and the vertices taken
/// out go back in by Delaunay insertion. Anything the repair does not handle (see SlabRepair; more than
/// max(32, n / 16) vertices to take out, an inverted triangle with all corners on the boundary, a
/// re-inserted point outside the hull or exactly on an edge) falls back to triangulateSlab(points,
/// values, polygon, mode, mesh, stop). Either way `mesh` ends as the Delaunay triangulation of the new
/// points (isDelaunay holds; with cocircular points it may pick other diagonals than triangulateSlab).
/// No state beyond the mesh itself: the adjacency is rebuilt in per-thread scratch of about 90 bytes per
/// point of the largest slab repaired on that thread. Returns false, with `mesh` cleared, when a stop
/// was requested. Throws as triangulateSlab. With `fallbackOrder` set, a fallback is
/// triangulateSlabInOrder(points, values, polygon, mode, *fallbackOrder, mesh, stop) instead (an empty
/// order inserts in index order: for points already in spatial order, as FramePipeline keeps them).
bool repairSlabMesh(std::span<const glm::vec2> points, std::span<const float> values,
                    std::span<const glm::vec2> polygon, BoundaryMode mode, SlabMesh& mesh,
                    SlabRepairStats* stats = nullptr, std::stop_token stop = {},
                    const std::span<const std::uint32_t>* fallbackOrder = nullptr);

/// CGAL's spatial (multiscale Hilbert) order of `points`: the indices of the finite points, sorted as
/// triangulateSlab sorts them before inserting (non-finite points are left out). For a later
/// triangulateSlabInOrder of the same points after a small motion.
std::vector<std::uint32_t> spatialOrder(std::span<const glm::vec2> points);

/// As triangulateSlab, but inserting the data points in the given `order` (indices into points, each at
/// most once; typically spatialOrder() of the slab in an earlier frame) from the previous point's face,
/// without CGAL's spatial sort. Points missing from `order` are inserted after it, in index order (so
/// the result is the Delaunay triangulation of all points, whatever the order). Same result as
/// triangulateSlab up to cocircular ties. Throws RangeError as triangulateSlab and for an index >=
/// points.size() or repeated in `order`.
bool triangulateSlabInOrder(std::span<const glm::vec2> points, std::span<const float> values,
                            std::span<const glm::vec2> polygon, BoundaryMode mode,
                            std::span<const std::uint32_t> order, SlabMesh& out, std::stop_token stop = {});

/// True when `mesh` is valid (SlabMesh::isValid), every triangle is counter-clockwise with positive area
/// and every edge shared by two triangles is locally Delaunay (the opposite vertex is not strictly inside
/// the circumcircle), decided with exact predicates; locally Delaunay everywhere implies the empty
/// circumcircle property for a triangulation. Also false when an edge is used by more than two triangles
/// or twice in the same direction. O(t log t) for t triangles; meant for tests and isValid-style checks.
bool isDelaunay(const SlabMesh& mesh);

/// Baseline for benchmarks: the plain CGAL 2D Delaunay triangulation of `points` (range insertion of bare
/// points, no info, no export, single thread). Returns the number of finite faces. Non-finite points are
/// not allowed (undefined behaviour).
std::size_t rawDelaunayFaceCount(std::span<const glm::vec2> points);

/// For the benchmark of a sorted-input path: the two parts of rawDelaunayFaceCount timed apart, CGAL's
/// spatial (Hilbert) sort of the points and the insertion of the sorted points one after the other, each
/// from the face of the previous one (what CGAL's range insertion does after its sort). Seconds.
struct RawDelaunayParts {
    double sortSeconds = 0.0;
    double insertSeconds = 0.0;
    std::size_t faces = 0;
};
RawDelaunayParts rawDelaunayParts(std::span<const glm::vec2> points);

} // namespace slabcast
