// SPDX-License-Identifier: BSD-3-Clause
#include "reference/tet_mesh.h"

#include "data/error.h"
#include "hierarchy/delaunay_3d.h"

#include <glm/geometric.hpp>

#include <cassert>
#include <cmath>
#include <string>

namespace slabcast {

double orientedVolume6(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d) {
    return glm::dot(b - a, glm::cross(c - a, d - a));
}

Bounds TetMesh::bounds() const {
    Bounds box;
    for (const auto& tet : tets)
        for (std::uint32_t v : tet) box.extend(origin + positions[v]);
    return box;
}

namespace {

using Tet = std::array<std::uint32_t, 4>;

// Appends the tetrahedra of one cell, corners in VTK order.
void splitCell(CellType type, std::span<const std::uint32_t> c, std::vector<Tet>& out) {
    switch (type) {
    case CellType::Tetra:
        out.push_back({c[0], c[1], c[2], c[3]});
        break;
    case CellType::Hexahedron:
    case CellType::Voxel: {
        // Voxel corners are in x-fastest lattice order; hexahedron corners go round the bottom, then the top.
        const std::array<std::uint32_t, 8> h =
            type == CellType::Hexahedron ? std::array<std::uint32_t, 8>{c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]}
                                         : std::array<std::uint32_t, 8>{c[0], c[1], c[3], c[2], c[4], c[5], c[7], c[6]};
        // Six tets around the diagonal 0-6, one per face pair of the cube's boundary path 1-2-3-7-4-5-1.
        static constexpr int kRing[6] = {1, 2, 3, 7, 4, 5};
        for (int i = 0; i < 6; ++i) out.push_back({h[0], h[std::size_t(kRing[i])], h[std::size_t(kRing[(i + 1) % 6])], h[6]});
        break;
    }
    case CellType::Wedge:
        // Bottom triangle 0 1 2, top 3 4 5 (3 above 0).
        out.push_back({c[0], c[1], c[2], c[3]});
        out.push_back({c[1], c[2], c[3], c[4]});
        out.push_back({c[2], c[3], c[4], c[5]});
        break;
    case CellType::Pyramid:
        out.push_back({c[0], c[1], c[2], c[4]});
        out.push_back({c[0], c[2], c[3], c[4]});
        break;
    case CellType::PentagonalPrism:
    case CellType::HexagonalPrism: {
        // The rings fanned from corner 0 give n - 2 wedges (0, k, k + 1 | n, n + k, n + k + 1), each split as a
        // Wedge above. Neighbouring wedges split their shared quad (0, k, n + k, n) along the same diagonal
        // k - n, so the split is conforming inside the cell.
        const std::size_t n = type == CellType::PentagonalPrism ? 5 : 6;
        for (std::size_t k = 1; k + 1 < n; ++k) {
            const std::uint32_t w[6] = {c[0], c[k], c[k + 1], c[n], c[n + k], c[n + k + 1]};
            out.push_back({w[0], w[1], w[2], w[3]});
            out.push_back({w[1], w[2], w[3], w[4]});
            out.push_back({w[2], w[3], w[4], w[5]});
        }
        break;
    }
    case CellType::Polyhedron:
        assert(false && "polyhedra are split by splitPolyhedron");
        break;
    }
}

// Appends the tetrahedra of polyhedron `cell`: every face fanned from a new point at its corners' mean, every
// triangle joined to a new point at the mean of the cell's points; the new points' values are the same means
// of the corner values (of the face's corners, of the cell's points). Face centres are not shared with the
// neighbouring cell; being the mean of the same corners they coincide with its own (to rounding).
void splitPolyhedron(const Cells& cells, std::size_t cell, TetMesh& mesh, std::vector<Tet>& out) {
    const auto points = cells.corners(cell);
    glm::dvec3 centre(0.0);
    double value = 0.0;
    for (std::uint32_t p : points) {
        centre += mesh.positions[p];
        value += mesh.values[p];
    }
    const double count = static_cast<double>(points.size());
    const auto cellCentre = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.push_back(centre / count);
    mesh.values.push_back(value / count);
    forEachFace(cells.faces(cell), [&](std::span<const std::uint32_t> face) {
        glm::dvec3 faceCentre(0.0);
        double faceValue = 0.0;
        for (std::uint32_t p : face) {
            faceCentre += mesh.positions[p];
            faceValue += mesh.values[p];
        }
        const auto f = static_cast<std::uint32_t>(mesh.positions.size());
        mesh.positions.push_back(faceCentre / static_cast<double>(face.size()));
        mesh.values.push_back(faceValue / static_cast<double>(face.size()));
        for (std::size_t k = 0; k < face.size(); ++k) out.push_back({f, face[k], face[(k + 1) % face.size()], cellCentre});
    });
}

} // namespace

TetMesh TetMesh::fromVolume(const Volume& volume, std::size_t field) {
    if (field >= volume.fields.size())
        throw RangeError("TetMesh::fromVolume: field index " + std::to_string(field) + " outside [0, " +
                         std::to_string(volume.fields.size()) + ")");
    TetMesh mesh;
    mesh.origin = volume.origin;
    mesh.positions.resize(volume.pointCount());
    for (std::size_t i = 0; i < volume.pointCount(); ++i) mesh.positions[i] = glm::dvec3(volume.positions[i]);
    const std::vector<float>& values = volume.fields[field].values;
    mesh.values.assign(values.begin(), values.end());

    std::vector<Tet> all;
    if (!volume.cells.empty()) {
        mesh.sourceCells = volume.cells.size();
        const Cells& cells = volume.cells;
        for (std::size_t i = 0; i < cells.size(); ++i)
            if (cells.types[i] == CellType::Polyhedron) splitPolyhedron(cells, i, mesh, all);
            else splitCell(cells.types[i], cells.corners(i), all);
    } else {
        mesh.fromDelaunay = true;
        Tetrahedra dt = delaunayTetrahedra(volume.positions);
        mesh.duplicatePoints = dt.duplicatePoints;
        all = std::move(dt.cells);
    }
    mesh.tets.reserve(all.size());
    for (const Tet& t : all) {
        bool finite = true;
        for (std::uint32_t v : t) finite = finite && std::isfinite(mesh.values[v]);
        if (!finite) {
            ++mesh.nonFiniteTets;
            continue;
        }
        if (orientedVolume6(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], mesh.positions[t[3]]) == 0.0) {
            ++mesh.flatTets;
            continue;
        }
        mesh.tets.push_back(t);
    }
    return mesh;
}

} // namespace slabcast
