// SPDX-License-Identifier: BSD-3-Clause
#include "reference/tet_mesh.h"

#include "data/error.h"
#include "hierarchy/delaunay_3d.h"

#include <glm/geometric.hpp>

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
    }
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
        for (std::size_t i = 0; i < volume.cells.size(); ++i) splitCell(volume.cells.types[i], volume.cells.corners(i), all);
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
