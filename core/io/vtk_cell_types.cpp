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
