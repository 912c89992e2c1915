// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/transfer_function.h"
#include "pipeline/slab_consumer.h"
#include "render/compositor_settings.h"
#include "render/image.h"
#include "render/image_compositor.h"
#include "render/depth_extent.h"

#include <cstddef>
#include <memory>
#include <string>

namespace slabcast {

/// A multithreaded tile rasterizer that composites a frame's slabs, back to front, with premultiplied
/// "over" (C = c + (1 - a) C) into a float RGBA image: Slabcast's renderer without GL, and the independent
/// check of every GL image.
///
/// Geometry: a slab point (x, y) lies at view-space origin + (x, y, planeZ) and is projected with the frame
/// camera's projectionMatrix(width / height, near, far); pixel (col, row) is sampled at its centre
/// (col + 0.5, row + 0.5), row 0 at the top (NDC y up). Triangles are rasterized with exact integer edge
/// functions on a 1/256-pixel grid and a top-left fill rule, so the triangles of a mesh that do not overlap
/// cover each pixel at most once and shared edges are neither doubled nor missed.
///
/// Classification (settings().classification):
/// - PerFragment: the value is interpolated at the pixel and looked up in the transfer table; the alpha is
///   slabAlpha(opacity, unitDistance, length) with length = thickness (orthographic) or thickness / cos of
///   the angle between the pixel's ray and the view axis (perspective). NaN vertices (zero opacity): the
///   value is interpolated over the finite vertices alone and the alpha scaled by their barycentric weight.
/// - PerVertex: each vertex is classified (alpha from that vertex's ray angle; NaN -> transparent black) and
///   the premultiplied colours are interpolated.
///
/// Parallel over 64 x 64 tiles, each pixel written by one task, so images are bitwise identical for any
/// thread count. Slabs are drawn in batches: consumeSlab() projects, sets up and bins a slab (copying what it
/// needs, so its spans need not outlive the call), and a batch of slabs (about 128K triangles) is drawn tile by
/// tile, all its slabs over a tile while that tile is in cache, when it is full and at endFrame(); the image is
/// the same as drawing slab by slab. Not thread-safe itself: one frame at a time, from one thread.
class CpuCompositor : public ImageCompositor {
  public:
    static constexpr int kTileSize = 64;

    /// Throws RangeError as CompositorSettings::validate().
    explicit CpuCompositor(const CompositorSettings& settings = {});
    ~CpuCompositor() override;
    CpuCompositor(const CpuCompositor&) = delete;
    CpuCompositor& operator=(const CpuCompositor&) = delete;

    /// Takes effect at the next beginFrame(). Throws RangeError as CompositorSettings::validate().
    void setSettings(const CompositorSettings& settings) override;
    const CompositorSettings& settings() const override { return m_settings; }

    /// The transfer function used from the next beginFrame() on (a null table is allowed until then).
    void setTransferTable(std::shared_ptr<const TransferTable> table) override;

    /// Clears the image to transparent black at the settings' size. Throws RangeError when no transfer table
    /// is set or the frame's camera is invalid.
    void beginFrame(const FrameInfo& frame) override;
    /// Composites one slab over the image (drawn with its batch, by endFrame() at the latest). Slabs with a non-positive thickness, or (perspective) whose plane
    /// is not in front of the eye, draw nothing. Throws RangeError when called outside a frame, or when
    /// values and positions differ in size or a triangle index is out of range (nothing is drawn then).
    void consumeSlab(const MeshedSlab& slab) override;
    void endFrame(bool complete) override;

    /// The last frame: the volume's premultiplied RGBA over transparent black (while a frame runs: the batches
    /// drawn so far).
    const ImageRgba& image() const { return m_image; }
    /// image() over the settings' background, opaque.
    ImageRgba flattened() const { return m_image.flattenOver(m_frameSettings.background); }
    /// Draw the data's bounding box and/or the frame's clip box as opaque one-pixel wireframes (light grey and
    /// amber, as the GL compositor), hidden by nothing in front of them and covering the slabs behind them.
    void setWireframes(bool boundingBox, bool clipBox) override;
    /// Occupancy (issue 17): each slab counts, per pixel, only the length of its depth range that lies inside
    /// `surface` (the data's boundary, BoundarySurface) along that pixel's ray: 1 - exp(-sigma L_inside)
    /// instead of the whole thickness, so that silhouettes, holes, concavities and separate blocks have the
    /// data's shape; a ray that misses the data draws nothing. Each frame rasterizes the surface with the
    /// slabs' exact edge functions and fill rule into per-pixel sorted crossing lists (entries and exits, any
    /// number of them), for the frame's region (tiled exports included). Takes precedence over
    /// setDepthExtent. Null or an empty surface turns it off (the paper's method; the default).
    void setBoundary(std::shared_ptr<const BoundarySurface> surface) override;
    OccupancyStats occupancyStats() const override { return m_occupancy; }
    /// Clamps every slab, per pixel, to the depth range the data occupies along that pixel's ray (for an
    /// image of the settings' size, whole frame): a slab counts only the part of its thickness inside the
    /// data, and rays that miss the data draw nothing. Fixes the bias at silhouettes where a ray enters or
    /// leaves the data part-way through a slab. The extent comes from the exact reference
    /// (ReferenceRenderer::render); null turns the clamp off (the default).
    void setDepthExtent(std::shared_ptr<const DepthExtent> extent);
    void readImage(ImageRgba& out) const override { out = m_image; }
    int maxImageSide() const override { return ImageRgba::kMaxImageSide; }
    std::string name() const override { return "cpu"; }
    /// False while a frame runs or when the last one was cancelled.
    bool frameComplete() const { return m_complete; }
    /// Slabs composited into the current or last frame.
    std::size_t slabCount() const { return m_slabCount; }
    /// Triangles (or clipped pieces) that reached the rasterizer in the current or last frame.
    std::size_t triangleCount() const { return m_triangleCount; }

  private:
    /// Draws the slabs set up since the last flush, tile by tile, and empties the batch.
    void flushBatch();

    struct Impl;
    CompositorSettings m_settings;
    CompositorSettings m_frameSettings; ///< the settings the current frame runs with
    std::shared_ptr<const TransferTable> m_table;
    ImageRgba m_image;
    bool m_inFrame = false;
    std::shared_ptr<const DepthExtent> m_extent;
    std::shared_ptr<const BoundarySurface> m_boundary;
    OccupancyStats m_occupancy;
    bool m_showBounds = false;
    bool m_showClip = false;
    bool m_complete = false;
    std::size_t m_slabCount = 0;
    std::size_t m_triangleCount = 0;
    std::unique_ptr<Impl> m_impl;
};

} // namespace slabcast
