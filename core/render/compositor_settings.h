// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec3.hpp>

namespace slabcast {

/// Where the transfer function is applied.
enum class Classification {
    /// The scalar is interpolated across each triangle and looked up per pixel (sharp transfer functions).
    PerFragment,
    /// Each vertex is classified (colour and thickness-corrected alpha) and the premultiplied colours are
    /// interpolated across the triangle (the paper's Gouraud shading).
    PerVertex,
};

/// What every compositor (CPU, GL) is configured with.
struct CompositorSettings {
    int width = 512;  ///< image width in pixels, [1, 65536]
    int height = 512; ///< image height in pixels, [1, 65536]; width * height at most 2^28
    Classification classification = Classification::PerFragment;
    glm::dvec3 background{0.0}; ///< linear rgb the image is flattened over
    int threads = 0;            ///< worker threads, [0, 1024]; 0 = as many as the hardware has

    /// Throws RangeError, naming the member and its range, when a size is not a valid ImageRgba size,
    /// threads is outside [0, 1024], or a background component is not finite.
    void validate() const;
};

} // namespace slabcast
