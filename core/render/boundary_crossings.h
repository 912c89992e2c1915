// SPDX-License-Identifier: BSD-3-Clause
// Internal to the compositors: where each pixel's ray crosses the data's boundary surface in one frame.
#pragma once

#include <glm/mat4x4.hpp>

#include <cstdint>
#include <vector>

namespace slabcast {

struct BoundarySurface;
class WorkerPool;

/// Per pixel (row 0 at the top), the view-space depths where its ray crosses the surface, nearest first: pixel
/// p's are depths[start[p] .. start[p + 1]). Counted from the far end they pair up as exit, entry; an odd count
/// (the eye inside the data, perspective) leaves the nearest exit without an entry.
struct BoundaryCrossings {
    int width = 0, height = 0;
    std::vector<std::uint32_t> start; ///< width * height + 1 offsets
    std::vector<float> depths;
    std::vector<int> rowFirst, rowLast; ///< per row, the first and the last column with a crossing (first > last: none)
    std::uint32_t maxCount = 0;         ///< the most crossings of a pixel
};

/// Rasterizes `surface` for a frame with CpuCompositor's exact edge functions and top-left fill rule, so that a
/// closed surface gives every pixel an even count (the eye outside) and a ray along a shared edge is counted
/// once. `view`: data -> view space; `projection`: view -> clip space of the frame's region (width x height
/// pixels); a pinhole (`perspective`) sees what lies in front of the plane z = -nearDistance / 2 only. On
/// `pool` when given. Defined in cpu_compositor.cpp, beside the rasterizer it shares. Throws RangeError beyond
/// 2^32 crossings.
void computeBoundaryCrossings(const BoundarySurface& surface, const glm::dmat4& view, const glm::dmat4& projection,
                              bool perspective, double nearDistance, int width, int height, WorkerPool* pool,
                              BoundaryCrossings& out);

} // namespace slabcast
