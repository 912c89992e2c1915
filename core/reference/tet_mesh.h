// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace slabcast {

/// A tetrahedral mesh with one scalar per vertex: the piecewise-linear field the exact reference renderer
/// integrates. Vertex positions are in double, relative to `origin` (absolute data coordinates).
struct TetMesh {
    glm::dvec3 origin{0.0};
    std::vector<glm::dvec3> positions; ///< relative to origin: the volume's points, then polyhedra's centres
    std::vector<double> values;        ///< one per position; may be NaN
    std::vector<std::array<std::uint32_t, 4>> tets; ///< either orientation

    std::size_t sourceCells = 0;   ///< cells of the volume (0 for a Delaunay mesh)
    bool fromDelaunay = false;     ///< tets are the 3D Delaunay tetrahedra of the points
    std::size_t flatTets = 0;      ///< dropped: zero volume (in double)
    std::size_t nonFiniteTets = 0; ///< dropped: a vertex value that is NaN or infinite (transparent)
    std::size_t duplicatePoints = 0; ///< Delaunay only: points equal to another (in no tet)

    /// Absolute bounds of the vertices used by a tet (empty when there is none).
    Bounds bounds() const;

    /// Builds the mesh of `volume` with the values of field `field`: the volume's cells split into
    /// tetrahedra, or, when it has no cells, the 3D Delaunay tetrahedra of its points. Splits: hexahedron and
    /// voxel 6 around the 0-6 diagonal, wedge 3, pyramid 2, tetra 1; a pentagonal (hexagonal) prism's rings
    /// fanned from corner 0 into 3 (4) wedges of 3 tets each; a polyhedron by its faces: each face fanned
    /// from a new point at the mean of its corners, each of those triangles joined to a new point at the
    /// mean of the cell's points (one tet per face edge). The new points' values are the same means of the
    /// corner values, so a linear field stays exactly linear; they are appended after the volume's points.
    /// This is exact for convex polyhedra (and star-shaped ones seen from the centre); the tets of a
    /// polyhedron whose centre sees a face from behind overlap. The splits of neighbouring cells need not
    /// agree on a shared quadrilateral face: the renderer intersects every tet on its own and does not
    /// walk adjacency, so a non-conforming split only matters for non-planar faces (a gap or overlap as
    /// thin as the face's warp). Tets with zero volume or a non-finite vertex value are dropped and counted
    /// (non-finite values are transparent, as NaN is in the previewer). Every CellType is split; cells the
    /// readers do not keep (surface cells, convex point sets, Lagrange cells of higher order...) never reach
    /// it. Throws RangeError for a field index outside [0, fields).
    static TetMesh fromVolume(const Volume& volume, std::size_t field);
};

/// Signed volume times 6 of the tetrahedron (a, b, c, d): (b - a) . ((c - a) x (d - a)).
double orientedVolume6(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d);

} // namespace slabcast
