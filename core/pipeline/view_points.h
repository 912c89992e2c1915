// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <cstdint>
#include <utility>
#include <vector>

namespace slabcast {

/// A field value as the pipeline carries it: +-Inf becomes +-FLT_MAX, which the transfer function clamps to
/// its ends like any value beyond the range, while an infinity would turn every interpolated value of its
/// triangles into Inf or NaN (0 * Inf). NaN stays NaN (transparent).
inline float pipelineValue(float v) {
    if (std::isinf(v)) return v > 0 ? std::numeric_limits<float>::max() : std::numeric_limits<float>::lowest();
    return v;
}

/// The points of one frame in view space (eye at the origin, looking along -z), structure-of-arrays.
/// Point i is at `origin + (x[i], y[i], z[i])`: the float coordinates are relative to a double view-space
/// origin (the view-space image of the volume's origin), so data far from the coordinate origin keeps its
/// spacing. `index[i]` is the point's index in the source Volume, `value[i]` its scalar.
///
/// The slicer permutes all five arrays together; their sizes are always equal. The buffers are meant to
/// be reused from frame to frame: resize() never shrinks the capacity.
struct ViewPoints {
    glm::dvec3 origin{0.0};
    std::vector<float> x, y, z;
    std::vector<std::uint32_t> index;
    std::vector<float> value;

    std::size_t clipped = 0;   ///< points of the last transform outside its clip box
    std::size_t nonFinite = 0; ///< points of the last transform dropped for a non-finite position

    std::size_t size() const { return z.size(); }
    bool empty() const { return z.empty(); }

    /// Resizes every array to `n` points (keeping the capacity when shrinking).
    void resize(std::size_t n) {
        x.resize(n);
        y.resize(n);
        z.resize(n);
        index.resize(n);
        value.resize(n);
    }

    /// Swaps points i and j in every array.
    void swapPoints(std::size_t i, std::size_t j) {
        std::swap(x[i], x[j]);
        std::swap(y[i], y[j]);
        std::swap(z[i], z[j]);
        std::swap(index[i], index[j]);
        std::swap(value[i], value[j]);
    }

    /// Absolute view-space position of point i, in double.
    glm::dvec3 viewPosition(std::size_t i) const { return origin + glm::dvec3(x[i], y[i], z[i]); }
};

} // namespace slabcast
