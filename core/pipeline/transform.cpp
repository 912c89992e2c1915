// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/transform.h"

#include "data/error.h"

#include <glm/mat3x3.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace slabcast {

void transformToView(const Volume& volume, const Field& field, const Camera& camera, ViewPoints& out,
                     const std::optional<Bounds>& clipBox) {
    const glm::dmat4 view = camera.viewMatrix(); // validates the camera
    const std::size_t n = volume.pointCount();
    if (field.values.size() != n)
        throw RangeError("field '" + field.name + "' has " + std::to_string(field.values.size()) +
                         " values for " + std::to_string(n) + " points");
    if (n > std::numeric_limits<std::uint32_t>::max())
        throw RangeError("point count " + std::to_string(n) + " outside [0, 2^32 - 1]");

    // view * (origin + p) = view * origin + R * p for the rigid view matrix: transforming the small float
    // offsets by the rotation alone avoids the cancellation of subtracting two large view positions.
    const glm::dmat3 rotation(view);
    out.origin = glm::dvec3(view * glm::dvec4(volume.origin, 1.0));
    out.clipped = 0;
    out.nonFinite = 0;
    out.resize(n); // within capacity from the second frame on

    const glm::dvec3 origin = volume.origin;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3& p = volume.positions[i];
        if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
            ++out.nonFinite;
            continue;
        }
        const glm::dvec3 rel(p);
        if (clipBox) {
            const glm::dvec3 a = origin + rel;
            if (!(a.x >= clipBox->min.x && a.x <= clipBox->max.x && a.y >= clipBox->min.y &&
                  a.y <= clipBox->max.y && a.z >= clipBox->min.z && a.z <= clipBox->max.z)) {
                ++out.clipped;
                continue;
            }
        }
        const glm::dvec3 v = rotation * rel;
        out.x[kept] = static_cast<float>(v.x);
        out.y[kept] = static_cast<float>(v.y);
        out.z[kept] = static_cast<float>(v.z);
        out.index[kept] = static_cast<std::uint32_t>(i);
        out.value[kept] = field.values[i];
        ++kept;
    }
    out.resize(kept);
}

} // namespace slabcast
