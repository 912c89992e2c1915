// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/camera.h"

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

namespace slabcast {

/// What a consumer needs to place the slabs of one frame. Slab coordinates are view-space coordinates
/// relative to `origin`: a point (x, y) of a slab with plane z `planeZ` is at view-space
/// origin + (x, y, planeZ). View space has the eye at the coordinate origin, looking along -z.
struct FrameInfo {
    Camera camera;          ///< the frame's camera (absolute data coordinates)
    glm::dmat4 view{1.0};   ///< camera.viewMatrix(): data -> view space
    glm::dvec3 origin{0.0}; ///< view-space point the slab coordinates are relative to
    NearFar depth;          ///< near/far distances that hold the data (or the clip box)
    std::optional<Bounds> clipBox; ///< absolute data coordinates, when one is set
    Bounds bounds;          ///< the data's bounds (absolute)
};

/// One slab's mesh as delivered to a consumer, strictly back to front. The spans point into the pipeline's
/// buffers. They are valid during the consumeSlab() call that receives them, and for as long as the consumer
/// keeps a copy of `owner`: the pipeline then never writes into those buffers again (a later frame that
/// re-meshes, re-culls or re-reads values works on fresh ones), so a consumer that must keep a frame (the
/// viewport composites it over several paints, and again after a colour edit) holds the owner instead of
/// copying the mesh.
struct MeshedSlab {
    std::size_t order = 0;  ///< index back to front among this frame's delivered slabs (0 = farthest)
    double zFar = 0.0;      ///< slab range, view-space z relative to FrameInfo::origin.z (zFar < zNear)
    double zNear = 0.0;
    double planeZ = 0.0;    ///< the mid-plane the mesh lies on, relative to FrameInfo::origin.z
    double thickness = 0.0; ///< zNear - zFar in data units; a ray at angle theta to the view axis crosses
                            ///< thickness / cos(theta) (perspective), thickness (orthographic)
    std::span<const glm::vec2> positions; ///< on the mid-plane, relative to FrameInfo::origin.x, .y
    std::span<const float> values;        ///< one per position; NaN = zero opacity at that vertex
    std::span<const std::uint32_t> triangles; ///< visible triangles, 3 indices each, counter-clockwise
    std::size_t culledTriangles = 0;      ///< triangles of the mesh dropped by transfer-function culling
    /// Keeps positions, values and triangles alive and unchanged; FramePipeline always sets it. Release it
    /// from any thread.
    std::shared_ptr<const void> owner;
};

/// Receives a frame's slabs, back to front, on the thread that called FramePipeline::render(); a
/// compositor implements it. Exceptions thrown by a consumer cancel the frame and propagate out of
/// render().
class SlabConsumer {
  public:
    virtual ~SlabConsumer() = default;
    /// Before the first slab.
    virtual void beginFrame(const FrameInfo& frame) = 0;
    /// One slab, in order; slabs without a visible triangle are not delivered.
    virtual void consumeSlab(const MeshedSlab& slab) = 0;
    /// After the last slab; `complete` is false when the frame was cancelled (the image is partial).
    virtual void endFrame(bool complete) = 0;
};

} // namespace slabcast
