// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/transfer_function.h"
#include "pipeline/slab_consumer.h"
#include "render/compositor_settings.h"
#include "render/image.h"
#include "render/image_compositor.h"

#include <memory>
#include <string>

namespace slabcast {

/// The OpenGL compositor (core profile 3.3): uploads each slab's mesh as it arrives and draws it back to
/// front with premultiplied-alpha "over" blending into an RGBA32F framebuffer (8-bit blending drifts 6% after
/// 100 slabs of alpha 0.01, see ../shared/REFERENCE.md). Classification per fragment (the value interpolated
/// and looked up in a linearly filtered 1D float texture of the TransferTable) or per vertex; the slab's
/// thickness enters the opacity as slabAlpha() does, per pixel ray for a perspective camera. A NaN vertex
/// value is transparent: the value is interpolated over the finite vertices and the alpha faded by their
/// weight, exactly as the CPU compositor does. Optional bounding-box and clip-box wireframes are drawn first,
/// opaque, with depth, so that slabs in front of a line cover it and slabs behind it do not.
///
/// Every call needs the same current OpenGL 3.3 core context (a QOpenGLWidget's, or an OffscreenGl's), and so
/// does the destructor, to free the GL objects.
class GlCompositor : public ImageCompositor {
  public:
    GlCompositor();
    ~GlCompositor() override;
    GlCompositor(const GlCompositor&) = delete;
    GlCompositor& operator=(const GlCompositor&) = delete;

    /// Compiles the shaders. Throws Error with the GL log when the context cannot run them (not 3.3 core).
    void initialize();

    /// Throws RangeError as CompositorSettings::validate(), or when the size exceeds the GL limit
    /// (maxFramebufferSize(); render larger frames in tiles).
    void setSettings(const CompositorSettings& settings) override;
    const CompositorSettings& settings() const override { return m_settings; }
    void setTransferTable(std::shared_ptr<const TransferTable> table) override;
    /// Draw the data's bounding box and/or the clip box (when the frame has one) as wireframes.
    void setWireframes(bool boundingBox, bool clipBox) override;
    /// Occupancy, as CpuCompositor::setBoundary: each frame peels the surface's layers (view-space depths,
    /// nearest first, ordered by window depth and then by triangle so that coincident faces stay two layers)
    /// into a float texture array, and each slab fragment counts only its depth inside the data. At most
    /// maxBoundaryLayers() layers per pixel; a pixel with more keeps the whole slab (the paper's method), and
    /// occupancyStats().overflowPixels counts them. Uploaded at the next beginFrame.
    void setBoundary(std::shared_ptr<const BoundarySurface> surface) override;
    OccupancyStats occupancyStats() const override;
    /// The layer cap, [2, kMaxBoundaryLayers] (default 32); throws RangeError outside.
    static constexpr int kMaxBoundaryLayers = 32;
    void setMaxBoundaryLayers(int layers);
    int maxBoundaryLayers() const { return m_maxLayers; }
    /// Where the occupancy's layers come from. GpuPeeling: depth peeling as above, one pass per layer, each
    /// waiting for its occlusion query. Cpu: the crossings CpuCompositor rasterizes (its exact edge functions
    /// and fill rule, on this machine's cores), uploaded into the same layers; the same cap and overflow rule.
    /// Auto (the default): Cpu on a software rasterizer (llvmpipe, softpipe, SwiftShader), whose "GPU" is those
    /// same cores and where the peeling's query waits cost most of the pass (bluntfin at 512x512 on llvmpipe:
    /// 5 passes, about 26 ms, against about 5 ms on the CPU), except for a convex hull seen from outside its
    /// bounds (one GPU pass, no query); GpuPeeling on a GPU.
    enum class OccupancySource { Auto, GpuPeeling, Cpu };
    void setOccupancySource(OccupancySource source) { m_occupancySource = source; }
    OccupancySource occupancySource() const { return m_occupancySource; }
    /// True when Auto takes the CPU's crossings: the context's renderer is a software rasterizer (after initialize).
    bool softwareRenderer() const;

    void beginFrame(const FrameInfo& frame) override;
    void consumeSlab(const MeshedSlab& slab) override;
    void endFrame(bool complete) override;

    /// Reads the frame back: premultiplied RGBA over transparent black, row 0 at the top.
    ImageRgba image() const;
    void readImage(ImageRgba& out) const override { out = image(); }
    int maxImageSide() const override { return maxFramebufferSize(); }
    std::string name() const override { return "gl (" + renderer() + ")"; }
    /// The colour texture (GL_RGBA32F) of the last COMPLETE frame (the one endFrame finished), for a viewport
    /// to draw; 0 before the first endFrame. Double buffered: a frame begun after it draws into a second
    /// texture, so this one stays valid (and unchanged) until that frame's endFrame swaps them.
    unsigned int texture() const;
    /// Continues the frame begun with beginFrame (and not yet ended) after other GL work on the context, e.g.
    /// across QOpenGLWidget::paintGL calls: re-binds the frame's framebuffer, viewport, program and its
    /// uniforms, transfer-table texture (unit 0), vertex array and depth/blend state, so that consumeSlab
    /// can go on. The frame keeps the settings and table it was begun with. Throws Error when no frame is
    /// open (no beginFrame since the last endFrame).
    void resumeFrame();
    /// True between beginFrame and endFrame.
    bool frameOpen() const { return m_frameOpen; }
    /// The largest width or height the context's framebuffers take.
    int maxFramebufferSize() const;
    /// Renderer string of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    std::string renderer() const;

    /// Triangles drawn in the last frame.
    std::size_t trianglesDrawn() const { return m_trianglesDrawn; }

  private:
    struct Gl;
    void drawWireframes();
    void bindSlabState();
    void peelBoundary();
    void uploadCpuCrossings();
    std::unique_ptr<Gl> m_gl;
    CompositorSettings m_settings;
    std::shared_ptr<const TransferTable> m_table;
    bool m_tableDirty = true;
    bool m_showBounds = false;
    bool m_showClip = false;
    FrameInfo m_frame;
    std::size_t m_trianglesDrawn = 0;
    std::shared_ptr<const TransferTable> m_frameTable; ///< the table the open frame was begun with
    bool m_frameLines = false;                         ///< the open frame drew wireframes (depth test on)
    bool m_frameOpen = false;
    std::shared_ptr<const BoundarySurface> m_boundary;
    bool m_boundaryDirty = false;
    int m_maxLayers = 32;
    OccupancySource m_occupancySource = OccupancySource::Auto;
};

/// An offscreen OpenGL 3.3 core context made current on the calling thread, for headless rendering (the CLI,
/// tests). Needs a QGuiApplication and a display (xvfb will do).
class OffscreenGl {
  public:
    OffscreenGl();
    ~OffscreenGl();
    OffscreenGl(const OffscreenGl&) = delete;
    OffscreenGl& operator=(const OffscreenGl&) = delete;

    /// Creates the context and makes it current; false, with reason() set, when there is none to be had.
    bool create();
    const std::string& reason() const { return m_reason; }
    void makeCurrent();

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::string m_reason;
};

} // namespace slabcast
