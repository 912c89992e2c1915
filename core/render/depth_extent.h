// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

namespace slabcast {

/// Per pixel of an image, the view-space depth range the data occupies along the pixel's ray: z of the first
/// entry (the nearest, largest z) and of the last exit (the farthest); NaN where the ray misses the data.
/// Absolute view space (the eye at the origin, looking along -z).
struct DepthExtent {
    int width = 0, height = 0;
    std::vector<float> front, back; ///< row by row, row 0 at the top
};

} // namespace slabcast
