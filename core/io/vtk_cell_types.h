// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

#include <optional>
#include <string>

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

/// Why a cell of VTK type `vtkType` with `nodes` nodes is refused, or nullopt when the count fits: a linear
/// type (10 to 16) must have exactly its corners; more nodes are quadratic cells written with a linear type
/// code (issue 20: hexahedra with 20 ids, wedges with 15), whose mid-side nodes, often 0 or NaN, would join the
/// point cloud as if they were data. The message names the count and the type the writer should have used.
/// Higher-order and polyhedral types: nullopt (their node counts vary; too few is checked by the readers).
std::optional<std::string> linearNodeCountProblem(long long vtkType, std::uint64_t nodes);

/// The VTK type id Slabcast writes for a kept cell type (10 to 16, 42).
int vtkTypeId(CellType type);

} // namespace slabcast
