// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/camera.h"
#include "pipeline/view_points.h"

#include <optional>

namespace slabcast {

class WorkerPool;

/// Stage 1 of the slab pipeline: maps a volume's points to view space for `camera` (viewing along -z).
///
/// Computes in double and stores float relative to `out.origin`, the view-space image of the volume's
/// origin; only the camera's rotation touches the float offsets, so data at 1e6 with spacing 1e-3 keeps
/// its spacing. Copies `field`'s value and the source index of every kept point. Points outside
/// `clipBox` (absolute data coordinates, inclusive; an empty box drops every point) and points with a
/// non-finite position are dropped and counted in `out.clipped` and `out.nonFinite`. The kept points
/// stay in source order.
///
/// Reuses `out`'s buffers: no allocation when their capacity suffices (the same size as last frame).
/// Throws RangeError for an invalid camera, a field whose size differs from the point count, or more
/// than 2^32 - 1 points.
void transformToView(const Volume& volume, const Field& field, const Camera& camera, ViewPoints& out,
                     const std::optional<Bounds>& clipBox = std::nullopt);

/// As above, in chunks on `pool` (null: on the calling thread), with the same result. Must not be called
/// from one of the pool's workers (it would run serially).
void transformToView(const Volume& volume, const Field& field, const Camera& camera, ViewPoints& out,
                     const std::optional<Bounds>& clipBox, WorkerPool* pool);

/// Re-transforms the points `out` already holds for `camera`, keeping their order (a gather): point i is
/// source point out.index[i], its view-space coordinates and `field`'s value are rewritten, the indices are
/// not touched (nor out.clipped / out.nonFinite), and out.origin is set as transformToView() sets it. For a
/// frame that keeps the previous frame's slab assignment (temporal coherence, FramePipeline). The arrays
/// are resized to out.index.size() (the coordinates may have been released). In chunks on `pool` (null:
/// the calling thread), same result. Throws RangeError for an invalid camera, a field whose size differs
/// from the point count, or an index outside [0, pointCount).
void transformToViewInOrder(const Volume& volume, const Field& field, const Camera& camera, ViewPoints& out,
                            WorkerPool* pool = nullptr);

} // namespace slabcast
