// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/transfer_function.h"
#include "pipeline/slab_consumer.h"
#include "render/compositor_settings.h"
#include "render/image.h"

#include <cstddef>
#include <memory>
#include <string>

namespace slabcast {

struct BoundarySurface;

/// What the occupancy did in a frame (ImageCompositor::setBoundary).
struct OccupancyStats {
    bool on = false;               ///< the frame used a boundary surface
    int layers = 0;                ///< GL: the most boundary layers of a pixel, up to the cap; CPU: 0
    std::size_t crossings = 0;     ///< CPU: boundary crossings of all pixels; GL: 0
    std::size_t overflowPixels = 0; ///< GL: pixels with more layers than the cap (they keep whole slabs)
    double seconds = 0.0;          ///< time spent on the surface in beginFrame
};

/// A compositor that produces an image: the CPU one (CpuCompositor) and the OpenGL one (GlCompositor). Frame
/// export and the CLI drive either through this interface.
class ImageCompositor : public SlabConsumer {
  public:
    /// Throws RangeError for invalid settings or an image larger than maxImageSide().
    virtual void setSettings(const CompositorSettings& settings) = 0;
    virtual const CompositorSettings& settings() const = 0;
    virtual void setTransferTable(std::shared_ptr<const TransferTable> table) = 0;
    /// Draw the data's bounding box and/or the frame's clip box (when it has one) as wireframes.
    virtual void setWireframes(bool boundingBox, bool clipBox) = 0;
    /// Occupancy (issue 17): with a surface, each slab counts, per pixel, only the length of its depth range
    /// inside the data's boundary (and the clip box) along that pixel's ray, so that silhouettes, holes,
    /// concavities and separate blocks keep the data's shape and a ray that misses the data draws nothing.
    /// Null or an empty surface turns it off (the paper's method). Takes effect at the next beginFrame.
    virtual void setBoundary(std::shared_ptr<const BoundarySurface> surface) = 0;
    virtual OccupancyStats occupancyStats() const = 0;
    /// The last frame's image (premultiplied RGBA over transparent black, row 0 at the top) into
    /// `out`, resized as needed.
    virtual void readImage(ImageRgba& out) const = 0;
    /// The largest image side one frame may have; larger frames are rendered region by region.
    virtual int maxImageSide() const = 0;
    /// "cpu" or "gl", with the renderer for GL, for messages and file attributes.
    virtual std::string name() const = 0;
};

} // namespace slabcast
