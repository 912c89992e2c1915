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
