// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/mat4x4.hpp>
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
    glm::dvec3 background{0.0}; ///< rgb the image is flattened over (display values, as the colours)
    int threads = 0;            ///< worker threads, [0, 1024]; 0 = as many as the hardware has

    /// A frame larger than one image is rendered region by region: the image is the width x height window
    /// at (regionX, regionY) (pixels, row 0 at the top) of a frameWidth x frameHeight frame. 0 for the frame
    /// size means the image is the whole frame.
    int frameWidth = 0;  ///< [0, 2^20]
    int frameHeight = 0; ///< [0, 2^20]
    int regionX = 0;
    int regionY = 0;

    int fullWidth() const { return frameWidth > 0 ? frameWidth : width; }
    int fullHeight() const { return frameHeight > 0 ? frameHeight : height; }
    /// Maps the whole frame's clip space onto the region's: applied after the camera's projection (whose
    /// aspect is fullWidth / fullHeight), a pixel of the frame lands on the same pixel of the region.
    glm::dmat4 regionMatrix() const;

    /// Throws RangeError, naming the member and its range, when a size is not a valid ImageRgba size,
    /// threads is outside [0, 1024], a background component is not finite, a frame side is outside
    /// [0, 2^20], or the region does not lie inside the frame.
    void validate() const;
};

} // namespace slabcast
