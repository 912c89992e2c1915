// SPDX-License-Identifier: BSD-3-Clause
#include "io/vtk_cell_types.h"

namespace slabcast {

VtkCellInfo vtkCellInfo(long long t) {
    auto volume = [](CellType c) { return VtkCellInfo{VtkCellKind::Volume, c}; };
    switch (t) {
    // Linear volume cells.
    case 10: return volume(CellType::Tetra);
    case 11: return volume(CellType::Voxel);
    case 12: return volume(CellType::Hexahedron);
    case 13: return volume(CellType::Wedge);
    case 14: return volume(CellType::Pyramid);
    case 15: return volume(CellType::PentagonalPrism);
    case 16: return volume(CellType::HexagonalPrism);
    case 42: return volume(CellType::Polyhedron); // its faces come from the file's face arrays
    // Higher-order cells list their corner nodes first, in the linear cell's order.
    case 24: case 71: case 78: return volume(CellType::Tetra);
    case 25: case 29: case 33: case 72: case 79: return volume(CellType::Hexahedron);
    case 26: case 31: case 32: case 73: case 80: return volume(CellType::Wedge);
    case 27: case 37: case 74: case 81: return volume(CellType::Pyramid);
    default: break;
    }
    const bool known = (t >= 0 && t <= 9) || (t >= 21 && t <= 23) || t == 28 || t == 30 ||
                       (t >= 34 && t <= 36) || t == 41 || (t >= 51 && t <= 56) || (t >= 60 && t <= 70) ||
                       (t >= 75 && t <= 77);
    return {known ? VtkCellKind::Skipped : VtkCellKind::Unknown, CellType::Tetra};
}

std::optional<std::string> linearNodeCountProblem(long long vtkType, std::uint64_t nodes) {
    const VtkCellInfo info = vtkCellInfo(vtkType);
    if (info.kind != VtkCellKind::Volume || vtkType < 10 || vtkType > 16) return std::nullopt;
    const std::uint64_t corners = std::uint64_t(cornerCount(info.type));
    if (nodes <= corners) return std::nullopt; // too few: the readers' own message
    std::string hint;
    switch (vtkType) {
    case 10: hint = nodes == 10 ? " (a quadratic tetrahedron is type 24)" : ""; break;
    case 11: case 12:
        hint = nodes == 20 ? " (a 20-node quadratic hexahedron is type 25)"
               : nodes == 27 ? " (a 27-node triquadratic hexahedron is type 29)" : "";
        break;
    case 13:
        hint = nodes == 15 ? " (a 15-node quadratic wedge is type 26)"
               : nodes == 18 ? " (an 18-node biquadratic wedge is type 32)" : "";
        break;
    case 14: hint = nodes == 13 ? " (a 13-node quadratic pyramid is type 27)" : ""; break;
    default: break;
    }
    return "lists " + std::to_string(nodes) + " nodes, but a " + std::string(cellTypeName(info.type)) + " (VTK type " +
           std::to_string(vtkType) + ") has " + std::to_string(corners) +
           ": quadratic cells written with a linear type code?" + hint;
}

int vtkTypeId(CellType type) {
    switch (type) {
    case CellType::Tetra: return 10;
    case CellType::Voxel: return 11;
    case CellType::Hexahedron: return 12;
    case CellType::Wedge: return 13;
    case CellType::Pyramid: return 14;
    case CellType::PentagonalPrism: return 15;
    case CellType::HexagonalPrism: return 16;
    case CellType::Polyhedron: return 42;
    }
    return 0;
}

} // namespace slabcast
