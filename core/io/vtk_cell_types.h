// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

namespace slabcast {

/// What Slabcast does with a VTK cell type id (vtkCellType.h), shared by the XML and legacy readers.
enum class VtkCellKind {
    Volume,  ///< kept, as `type`, by its first cornerCount(type) nodes (linear and higher-order cells); a
             ///< polyhedron by all its nodes and its faces
    Skipped, ///< a known cell Slabcast does not keep (vertex, triangle, convex point set, Lagrange hexahedron...):
             ///< counted by type
    Unknown  ///< not a VTK cell type: the file is corrupt
};

struct VtkCellInfo {
    VtkCellKind kind = VtkCellKind::Unknown;
    CellType type = CellType::Tetra;
};

VtkCellInfo vtkCellInfo(long long vtkType);

/// The VTK type id Slabcast writes for a kept cell type (10 to 16, 42).
int vtkTypeId(CellType type);

} // namespace slabcast
