// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/camera.h"
#include "model/probe.h"
#include "model/transfer_function.h"
#include "pipeline/frame_pipeline.h"
#include "render/compositor_settings.h"

#include "color_legend.h"

#include <QMetaType>
#include <QOpenGLWidget>
#include <QPoint>

#include <cstdint>

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

class QTimer;

class QKeyEvent;

namespace slabcast {

class GlCompositor;
struct BoundarySurface;

/// The 3D view: draws one level of a hierarchy with the slab pipeline and the GL compositor, and lets the
/// user navigate: left drag rotates (trackball), middle or shift+left drag pans, the wheel zooms (dolly
/// for perspective, parallel scale for orthographic); keys R (reset), X/Y/Z (view along +axis, with shift
/// along -axis), I (isometric), O (orthographic/perspective).
///
/// Level of detail: with Auto on, a frame during navigation draws the finest level whose last frame time
/// (chooseAutoLevel) fits the budget; once the user stops, the view refines one level per frame down to the
/// finest (each refinement a worker frame; new input cancels it).
///
/// Threads: slicing and meshing run on a worker thread the viewport owns (FramePipeline::render; the viewport
/// keeps the delivered slabs with their owners, sharing the pipeline's meshes instead of copying them, and the
/// worker releases the pipeline's working points when it goes idle); the GUI thread only composites the last
/// complete buffered frame with the
/// GL compositor (an upload and a draw: fast on a GPU; with a software GL such as llvmpipe about 1 ms per
/// 1,000 points), whenever the frame, the table or the size changed; in chunks of at most about 15 ms per
/// paint (then update() continues it after the event loop turned), showing the last complete image until
/// the new one is done; a newer frame, table or size restarts it. A new view, or a change of levels,
/// field, clip box or level choice, requests a stop on the frame in flight and queues a new one (changes
/// within one event-loop turn coalesce); only the last requested view is meshed. One exception: during an
/// Auto navigation a navigation frame that has run for less than twice the budget (or than twice its
/// level's last time, when longer) runs to its end (the next view waits behind it), or a drag would show
/// nothing until the release. The GUI thread never waits for the worker,
/// except in the destructor (which stops the frame in flight, within milliseconds). A transfer-function
/// edit redraws the buffered frame with the new table at once; when its opacity changed (culling depends on
/// it) a worker frame re-delivers the cached meshes culled anew, queued behind the frame in flight, which it
/// does not stop (that frame's meshes stay good). Orthographic zoom/pan re-use the meshes.
class Viewport : public QOpenGLWidget {
    Q_OBJECT
  public:
    explicit Viewport(QWidget* parent = nullptr);
    ~Viewport() override;

    /// The levels to draw, finest first (all with the same fields). `newData` resets the camera and the
    /// field; otherwise (more levels of the same data arrived) the camera stays.
    void setLevels(std::vector<std::shared_ptr<const Volume>> levels, bool newData);
    const std::vector<std::shared_ptr<const Volume>>& levels() const { return m_levels; }
    /// Throws RangeError for a field index outside the volume's fields.
    void setField(int field);
    void setTransferFunction(const TransferFunction& tf);
    void setClipBox(const std::optional<Bounds>& box);
    /// Auto level of detail (with its budget in seconds), or always `fixedLevel` (clamped to the levels).
    void setLevelChoice(bool autoLevel, int fixedLevel, double budgetSeconds);
    /// As above, with a refinement cap for Auto: it never draws a level finer than `refineCap` (0 = finest;
    /// clamped to the levels), neither while navigating nor when it refines after the user stops. Throws
    /// RangeError for a negative cap.
    void setLevelChoice(bool autoLevel, int fixedLevel, double budgetSeconds, int refineCap);
    /// Auto's refinement cap (0 = refine to the finest level).
    int refineCap() const { return m_refineCap; }
    /// While the user navigates with Auto on, composite at 1/2, 1/4 or 1/8 of the resolution per side when
    /// the full-resolution composite of the level would take more than a quarter of the budget (the frame is shown
    /// scaled up, linearly filtered; the frames after the user stops are at full resolution). On by default:
    /// a software GL (llvmpipe) fills about 4 Mpixel-slabs per 10 ms, so 25 slabs at 1024x768 cannot keep a
    /// 33 ms budget at any level.
    void setReducedResolutionWhileNavigating(bool on);
    bool reducedResolutionWhileNavigating() const { return m_reduceWhileNavigating; }
    /// The divisor of the frame drawn last (1 = full resolution).
    int lastDivisor() const { return m_lastDivisor; }
    /// The largest divisor navigation uses.
    static constexpr int kMaxNavigationDivisor = 8;
    /// Whether the data's bounding box is drawn as a wireframe (default on); the clip box always is.
    void setShowBoundingBox(bool on);
    bool showBoundingBox() const { return m_showBoundingBox; }
    /// The rgb in [0, 1] the frame is drawn over, shown as it is (no sRGB encode, as ParaView shows it).
    void setBackground(const glm::dvec3& rgb);
    /// The colour legend (field name, the transfer function's colours, linear or log ticks) at the edge of
    /// the picture where it hides the least of the data; on by default.
    void setShowColorLegend(bool on);
    bool showColorLegend() const { return m_showLegend; }
    /// Where the legend was drawn in the last paint (widget pixels); empty when it was not.
    QRect colorLegendRect() const { return m_legendRect; }
    const ColorLegend& colorLegend() const { return m_legend; }
    /// The data's bounding box (or the clip box) projected into widget pixels; the whole widget when a
    /// corner is behind the eye.
    QRectF projectedDataRect() const;
    /// The point of the finest level under `pixel` (widget pixels), as a click reads it: probePoint() within
    /// 24 pixels (6 where points are that dense), the frontmost visible one, with the current field, transfer
    /// function and clip box.
    std::optional<ProbeResult> probe(QPointF pixel) const;
    /// The data's boundary surface (the same for every level) and whether the occupancy uses it: each slab
    /// then counts only its depth inside the data (ImageCompositor::setBoundary), in every frame, navigation
    /// frames at reduced resolution included. On by default; a null surface turns it off.
    void setBoundary(std::shared_ptr<const BoundarySurface> surface);
    const std::shared_ptr<const BoundarySurface>& boundary() const { return m_boundary; }
    void setOccupancy(bool on);
    bool occupancy() const { return m_occupancy; }
    /// The slicing, boundary mode and classification frames are drawn with (a session's: the same as its
    /// exports). Default: PipelineSettings' and per-fragment classification.
    void setPictureSettings(const SlicingParameters& slicing, BoundaryMode boundary, Classification classification);
    BoundaryMode boundaryMode() const { return m_settings.boundary; }
    Classification classification() const { return m_classification; }

    /// A key the viewport turns into a camera move: R, X, Y, Z, I, O, with Shift or none (Ctrl, Alt and Meta
    /// leave them to the window's shortcuts).
    static bool isViewKey(const QKeyEvent& event);

    const Camera& camera() const { return m_camera; }
    void setCamera(const Camera& camera);
    void resetCamera();
    void viewAlong(ViewAxis axis);
    void viewIsometric();
    void toggleProjection();
    /// Rotates as a left drag of (dx, dy) pixels does; pans and zooms as the mouse does (factor < 1 zooms in).
    void rotateBy(double dxPixels, double dyPixels);
    void panBy(double dxPixels, double dyPixels);
    void zoomBy(double factor);

    /// The level the last frame drew (0 = finest), -1 before the first.
    int lastLevel() const { return m_lastLevel; }
    /// Last frame times in seconds per level, from the request to the picture on screen (meshing,
    /// compositing and the waits between them), NaN when not measured (frames that re-used meshes are not
    /// counted: they say nothing about navigation). Auto chooses by them.
    std::vector<double> levelTimes() const;
    /// The GL compositor's renderer, empty before initializeGL.
    QString renderer() const;
    /// True while a frame is queued for the worker or being meshed (its result not yet shown).
    bool framePending() const;
    /// The paintGL calls the last (or current) composite of a buffered frame took: compositing runs in
    /// chunks of about kCompositeChunkSeconds per paint, each paint showing the last complete image until
    /// the new one is done, so a large frame never blocks the GUI thread for long.
    int compositePaints() const { return m_compositePaints; }
    /// True while a buffered frame is being composited over several paints.
    bool compositing() const { return m_compositing || m_compositeDirty; }
    /// The time one paintGL composites slabs for, at most (it composites at least one slab).
    static constexpr double kCompositeChunkSeconds = 0.015;
    /// The camera of the frame drawn last (what the compositor was given), empty before the first frame.
    std::optional<Camera> lastDrawnCamera() const { return m_drawnCamera; }

    /// Test hook: `hook` is called on the worker thread as each frame starts, with its level, after the frame
    /// counts as in flight (framePending(); a later request stops it or waits behind it) and before it
    /// meshes. It may block to hold the frame there, so that a test can fix the order of frames and user
    /// actions instead of racing them; it must return before the viewport is destroyed (the destructor
    /// joins the worker). Null (the default) calls nothing.
    void setFrameStartHookForTesting(std::function<void(int level)> hook);
    /// Test hook: the time one paint composites slabs for (default kCompositeChunkSeconds); 0 composites one
    /// slab per paint whatever the speed of the GL.
    void setCompositeChunkSecondsForTesting(double seconds);

  Q_SIGNALS:
    /// A frame was drawn: the level, its pipeline stats (consumeSeconds: the copy into the frame buffer on
    /// the worker plus the GL composite on the GUI thread), and the wall time of the whole frame, from the
    /// request to the composite (seconds).
    void frameRendered(int level, const slabcast::FrameStats& stats, double seconds);
    /// Emitted after frameRendered when no further frame is queued or meshing (Auto has refined to its
    /// end): the view shows the last requested state; e.g. the moment to take a screenshot.
    void idle();
    void renderFailed(const QString& message);
    /// A click (a left press and release without a drag) read the data under the cursor: `found` false
    /// when no point projects near it. See probe().
    void probed(bool found, const slabcast::ProbeResult& result);

  protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    /// Paints the colour legend over the frame with a QPainter (at the end of paintGL).
    void paintColorLegend();

    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;
    /// Pinch zoom: a native zoom gesture (touchpads: macOS, Wayland/libinput) or a QPinchGesture
    /// (touch screens) zooms as zoomBy does, by the gesture's scale change.
    bool event(QEvent* event) override;

  private:
    struct GlState;
    class Worker;
    struct BufferedFrame;
    /// Queues a worker frame for the current state at the next event-loop turn (bursts coalesce); unless
    /// `stopInFlight` is false (for every request of the burst), the frame in flight is stopped.
    void requestFrame(bool stopInFlight = true);
    void submitFrame();
    void frameArrived();
    /// Composites slabs of m_display (beginning a composite when m_compositeDirty) for about
    /// kCompositeChunkSeconds; true when the frame is done (its image is the compositor's texture()).
    bool compositeChunk();
    void releaseGl();
    void applyBoundary();
    /// The widget's width / height (1 before it has a size): the views frame the data for it.
    double aspect() const;
    void contextDestroyed();
    void beginInteraction();
    void endInteraction();
    int levelToDraw();
    /// The resolution divisor for a navigation frame of `level`, from the composite times measured so far.
    int navigationDivisorFor(const Volume* level);
    void drawBackgroundOnly();
    Bounds dataBounds() const;

    std::vector<std::shared_ptr<const Volume>> m_levels;
    std::map<const Volume*, double> m_times; ///< last re-meshing frame time per level
    /// Seconds per composited pixel of the last complete composite, per level.
    std::map<const Volume*, double> m_compositeCostPerPixel;
    bool m_reduceWhileNavigating = true;
    int m_navigationDivisor = 1; ///< the divisor navigation frames use now (with hysteresis)
    int m_lastDivisor = 1;
    PipelineSettings m_settings;
    std::unique_ptr<Worker> m_worker;          ///< owns the pipeline and the thread that meshes
    std::unique_ptr<BufferedFrame> m_display;  ///< the frame the GUI composites (GUI thread only)
    bool m_displayFresh = false;               ///< m_display arrived and was not yet composited
    bool m_compositeDirty = true;              ///< the compositor's texture does not show m_display yet
    double m_compositeSeconds = 0.0;           ///< the last GL composite of a buffered frame (all its chunks)
    bool m_compositing = false;                ///< a composite of m_display is open in the compositor
    std::size_t m_compositeNext = 0;           ///< the next slab of m_display to composite
    bool m_hasImage = false;                   ///< the compositor's texture() holds a complete frame
    int m_compositePaints = 0;                 ///< paintGL calls the current/last composite took
    double m_compositeChunkSeconds = kCompositeChunkSeconds;
    bool m_submitQueued = false;
    bool m_submitStops = false;                ///< the queued submit stops the frame in flight
    std::uint64_t m_requested = 0;             ///< generation of the last submitted frame
    std::optional<Camera> m_drawnCamera;
    const Volume* m_drawnVolume = nullptr;
    std::unique_ptr<GlCompositor> m_compositor;
    std::unique_ptr<GlState> m_gl;
    std::shared_ptr<const TransferTable> m_table;
    Camera m_camera;
    std::size_t m_field = 0;
    glm::dvec3 m_background{0.1, 0.1, 0.12};
    bool m_auto = true;
    int m_fixedLevel = 0;
    double m_budget = 0.033;
    int m_refineCap = 0;
    bool m_showBoundingBox = true;
    bool m_showLegend = true;
    TransferFunction m_tf;   ///< the one m_table samples (for the probe)
    QPoint m_pressAt;        ///< where the last press was, to tell a click from a drag
    ColorLegend m_legend;
    QRect m_legendRect;
    std::shared_ptr<const BoundarySurface> m_boundary;
    bool m_occupancy = true;
    Classification m_classification = Classification::PerFragment;
    bool m_interacting = false;
    int m_drawLevel = 0;
    int m_lastLevel = -1;
    QPoint m_lastMouse;
    Qt::MouseButton m_dragButton = Qt::NoButton;
    bool m_panning = false;
    QTimer* m_wheelIdle;
};

} // namespace slabcast

Q_DECLARE_METATYPE(slabcast::FrameStats)
Q_DECLARE_METATYPE(slabcast::ProbeResult)
