// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

namespace slabcast {

/// What Slabcast does with a VTK cell type id (vtkCellType.h), shared by the XML and legacy readers.
enum class VtkCellKind {
    Volume,  ///< kept, as `type`, by its first cornerCount(type) nodes (linear and higher-order cells)
    Skipped, ///< a known cell that is not a volume cell Slabcast keeps (vertex, triangle, polyhedron...): counted
    Unknown  ///< not a VTK cell type: the file is corrupt
};

struct VtkCellInfo {
    VtkCellKind kind = VtkCellKind::Unknown;
    CellType type = CellType::Tetra;
};

VtkCellInfo vtkCellInfo(long long vtkType);

} // namespace slabcast
