// SPDX-License-Identifier: BSD-3-Clause
#include "model/probe.h"

#include "data/error.h"

#include <glm/mat4x4.hpp>

#include <cmath>
#include <string>

namespace slabcast {

std::optional<ProbeResult> probePoint(const Volume& volume, std::size_t field, const Camera& camera, int width,
                                      int height, glm::dvec2 pixel, double radius, const TransferFunction& tf,
                                      const std::optional<Bounds>& clip) {
    if (field >= volume.fields.size())
        throw RangeError("probe: field index " + std::to_string(field) + " outside [0, " +
                         std::to_string(volume.fields.size()) + ")");
    if (width <= 0 || height <= 0)
        throw RangeError("probe: picture size " + std::to_string(width) + "x" + std::to_string(height));
    const NearFar nf = camera.nearFar(volume.bounds());
    // Relative to the volume's origin, as its positions are stored (float offsets, kept exact in double).
    const glm::dmat4 pv = camera.projectionMatrix(double(width) / height, nf.nearDistance, nf.farDistance) *
                          camera.viewMatrix();
    const glm::dmat4 toClip = pv * glm::dmat4(1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, volume.origin.x,
                                              volume.origin.y, volume.origin.z, 1.0);
    const std::vector<float>& values = volume.fields[field].values;
    // Rings of radius/4, radius/2 and radius: the nearest ring that holds a point is read, so that dense data
    // reads what is right under the cursor and sparse data still reads its nearest points.
    constexpr int kRings = 3;
    const double ring2[kRings] = {radius * radius / 16.0, radius * radius / 4.0, radius * radius};
    struct Best {
        std::optional<ProbeResult> any, visible;
        double anyDepth = 0.0, visibleDepth = 0.0;
    } best[kRings];
    for (std::size_t i = 0; i < volume.pointCount(); ++i) {
        const glm::dvec3 p(volume.positions[i]);
        const glm::dvec4 c = toClip * glm::dvec4(p, 1.0);
        if (!(c.w > 0.0)) continue; // behind the eye (perspective)
        const double x = (c.x / c.w * 0.5 + 0.5) * width;
        const double y = (0.5 - c.y / c.w * 0.5) * height;
        const double d2 = (x - pixel.x) * (x - pixel.x) + (y - pixel.y) * (y - pixel.y);
        if (!(d2 <= ring2[kRings - 1])) continue;
        const glm::dvec3 absolute = volume.origin + p;
        if (clip && (absolute.x < clip->min.x || absolute.y < clip->min.y || absolute.z < clip->min.z ||
                     absolute.x > clip->max.x || absolute.y > clip->max.y || absolute.z > clip->max.z))
            continue;
        const double depth = c.z / c.w;
        const double value = values[i];
        const bool visible = std::isfinite(value) && tf.opacityAt(tf.normalize(value)) > 0.0;
        const ProbeResult r{i, absolute, value, std::sqrt(d2), visible};
        int ring = 0;
        while (d2 > ring2[ring]) ++ring;
        Best& b = best[ring];
        if (!b.any || depth < b.anyDepth) b.any = r, b.anyDepth = depth;
        if (visible && (!b.visible || depth < b.visibleDepth)) b.visible = r, b.visibleDepth = depth;
    }
    for (const Best& b : best)
        if (b.any) return b.visible ? b.visible : b.any;
    return std::nullopt;
}

} // namespace slabcast
