// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/camera.h"
#include "model/transfer_function.h"

#include <glm/vec2.hpp>

#include <cstddef>
#include <optional>

namespace slabcast {

/// What a click on the picture reads: the data point under the cursor.
struct ProbeResult {
    std::size_t point = 0;     ///< its index in the volume
    glm::dvec3 position{0.0};  ///< absolute data coordinates
    double value = 0.0;        ///< the field's value there
    double pixelDistance = 0.0;  ///< from the cursor to the point's projection, in pixels
    bool visible = false;      ///< the transfer function gives its value some opacity
};

/// The point a click at `pixel` (picture pixels, origin top left) of a `width` x `height` picture of `camera`
/// reads: of the points of `volume` whose projection lies within radius / 4 pixels of it (else radius / 2,
/// else `radius`: dense data reads what is right under the cursor, sparse data its nearest points), the one
/// nearest to the eye whose value the transfer function `tf` makes visible (opacity above 0), else the one
/// nearest to the eye; nullopt when no point projects within `radius`. Points behind the eye are not read. Points outside `clip` (when
/// given) are not drawn, so not read either. Linear in the points (about 10 ms per million). Throws
/// RangeError for a field index outside the volume's fields or a non-positive size.
std::optional<ProbeResult> probePoint(const Volume& volume, std::size_t field, const Camera& camera, int width,
                                      int height, glm::dvec2 pixel, double radius, const TransferFunction& tf,
                                      const std::optional<Bounds>& clip = std::nullopt);

} // namespace slabcast
