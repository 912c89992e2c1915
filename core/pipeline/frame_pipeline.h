// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/camera.h"
#include "model/transfer_function.h"
#include "pipeline/slab_consumer.h"
#include "pipeline/slab_mesher.h"
#include "pipeline/slab_slicer.h"
#include "pipeline/view_points.h"

#include <glm/mat3x3.hpp>

#include <cstddef>
#include <memory>
#include <optional>
#include <stop_token>
#include <utility>
#include <vector>

namespace slabcast {

class WorkerPool;

/// The slicing a frame uses unless told otherwise: a target of 25 slabs, whatever the level's size. The
/// accuracy benchmark (README, "Run time against error") found 25 the best of 25/50/100/200 on every real
/// data set and the demo scenes: each slab is triangulated from its own points only, so thinner slabs blur
/// sideways more than they gain in depth.
inline constexpr int kDefaultTargetSlabCount = 25;

inline SlicingParameters defaultSlicing() {
    SlicingParameters s;
    s.targetSlabCount = kDefaultTargetSlabCount;
    return s;
}

/// What decides a frame's slabs and meshes, besides the view. Changing any of these re-meshes.
struct PipelineSettings {
    SlicingParameters slicing = defaultSlicing();
    /// `hull` had the lowest mean error over the real data sets at the default slicing and is the fastest
    /// (fewest triangles); `transparent` is as good on data that fills its box (README).
    BoundaryMode boundary = BoundaryMode::Hull;
    std::optional<Bounds> clipBox; ///< absolute data coordinates; points outside are dropped
    /// Nearest and transparent modes: each slab's bounding polygon covers the part of the box within the
    /// slab's whole depth, seen along the view rays (the convex hull of the box's cuts at the slab's near and
    /// far planes and its corners between them, projected onto the mid-plane as the points are), instead of
    /// the mid-plane's cut alone, so that every ray that crosses the data within the slab meets its mesh. For
    /// the occupancy (ImageCompositor::setBoundary), which trims the mesh to the data; without it the larger
    /// polygon would draw the box beyond the data.
    bool coverSlabDepth = false;
    /// Worker threads for slicing and meshing: 0 = one per hardware thread; 1 = everything on the thread
    /// that calls render(), in order (the serial reference). In [0, 256].
    int threads = 0;
    /// Frames of fewer points run serially whatever `threads` says: below about 15,000 points waking the
    /// workers costs as much as it saves (measured: 10,000 points took 5.8 ms on 2 threads and 5.6 ms on 1;
    /// 41,000 points 11.8 and 19.9 ms).
    std::size_t parallelMinPoints = 15'000;
    /// Drop triangles (and slabs) that the transfer function makes invisible. The image does not change.
    bool transferFunctionCulling = true;

    /// Temporal coherence for navigation (issue 9): a frame whose view differs from the last frame's only
    /// by a rotation (perspective: an orbit of the eye about the same centre at the same distance), with the
    /// same volume, clip box, slicing and boundary mode, keeps the slab assignment of the last re-sliced
    /// frame. The points are re-transformed in their kept order, each slab follows its points' mean depth,
    /// and its mesh is repaired by edge flips (repairSlabMesh, hull mode, small steps) or rebuilt by
    /// Delaunay insertion in the kept spatial order (triangulateSlabInOrder) -- the same triangulation of
    /// the slab's points, cheaper. The slabs then tilt against the view, which costs accuracy as the
    /// rotation accumulates: past `coherentMaxDegrees` since the last re-slice the frame is re-sliced.
    /// With this on, a re-sliced frame also puts each slab's points into spatial order (an in-place
    /// permutation of viewPoints(); same triangulation up to cocircular ties).
    ///
    /// Off by default: a coherent frame is a navigation frame, never a final picture. The viewport turns
    /// it on while the user drags, and off for the frames after the user lets go, so the picture the user
    /// stops on is a normal re-sliced one (a re-used coherent frame is re-sliced when this is off).
    bool coherentFrames = false;
    /// Accumulated rotation since the last re-sliced frame, in degrees, beyond which a frame re-slices. In
    /// [0, 90]. 4 degrees keeps the image error within 8% of a freshly sliced frame's on bluntfin and halos,
    /// isometric and axis views, both drag axes; 5 degrees reached +16% on bluntfin seen along +z
    /// (`coherence_bench --pipeline 1 --frames 0 --accuracy 2,3,4,5,7,10,20`: RMSE against the exact reference).
    double coherentMaxDegrees = 4.0;
    /// Edge-flip repair only while the rotation since the last frame is at most this (degrees, [0, 90]);
    /// larger steps invert too many triangles and the repair costs more than it saves, so ordered insertion
    /// is used. Also ordered from the frame after one in which the repair fell back on more than a quarter
    /// of the slabs, until the next re-slice (grid data, where the repair does not pay).
    double repairMaxStepDegrees = 1.0;

    /// Throws RangeError for slicing parameters, a thread count or a coherence bound outside their ranges,
    /// or an inverted clip box.
    void validate() const;
};

/// Counts and times of one render() call. Times are wall-clock seconds; the per-stage times of the worker
/// stages (slice, mesh, cull) are summed over the workers, so they can exceed the frame's wall time.
struct FrameStats {
    bool complete = false;     ///< false when the frame was cancelled
    bool reusedMeshes = false; ///< the slabs and meshes of the previous frame were re-used
    int threads = 0;
    /// Frames of fewer points run serially whatever `threads` says: below about 15,000 points waking the
    /// workers costs as much as it saves (measured: 10,000 points took 5.8 ms on 2 threads and 5.6 ms on 1;
    /// 41,000 points 11.8 and 19.9 ms).
    std::size_t parallelMinPoints = 15'000;
    std::size_t points = 0;        ///< points sliced (after the clip box and the near plane)
    std::size_t clippedPoints = 0; ///< dropped by the clip box, the near plane or a non-finite position
    std::size_t slabs = 0;         ///< slabs of the slicing, empty ones included
    std::size_t emptySlabs = 0;
    std::size_t deliveredSlabs = 0; ///< slabs with a visible triangle, handed to the consumer
    std::size_t triangles = 0;      ///< visible triangles delivered
    std::size_t culledTriangles = 0;
    std::size_t culledSlabs = 0; ///< non-empty slabs left with nothing visible
    std::size_t duplicatePoints = 0; ///< points equal to another of their slab after projection
    /// Temporal coherence (PipelineSettings::coherentFrames): the slab assignment of the last re-sliced
    /// frame was kept, the points re-transformed in its order and the slabs re-meshed.
    bool coherent = false;
    double coherentDegrees = 0.0;  ///< a coherent frame's accumulated rotation since the last re-slice
    std::size_t repairedSlabs = 0; ///< coherent frame: meshes repaired by edge flips
    std::size_t orderedSlabs = 0;  ///< coherent frame: meshes rebuilt by insertion in the kept order
    std::size_t fallbackSlabs = 0; ///< coherent frame: repairs that fell back to insertion
    double transformSeconds = 0.0;
    double sliceSeconds = 0.0;
    double meshSeconds = 0.0;
    double cullSeconds = 0.0;
    double consumeSeconds = 0.0; ///< inside the consumer, on the calling thread
    double totalSeconds = 0.0;
    /// Filled by whoever composites the frame (the pipeline does not see the occupancy): the most boundary
    /// layers of a pixel (GL), pixels beyond the layer cap (they keep whole slabs), the time of the pass.
    int occupancyLayers = 0;
    std::size_t occupancyOverflowPixels = 0;
    double occupancySeconds = 0.0;
};

/// The slab pipeline of sections 2 and 3 of the paper, for one volume and one field at a time: transform
/// (stage 1), adaptive slicing (2) and per-slab Delaunay meshing (3) in parallel, delivering every slab's
/// mesh to a SlabConsumer strictly back to front as soon as it and every slab behind it are ready (4).
///
/// Parallelism: the calling thread transforms the points and then consumes; a work-stealing pool slices
/// (a split hands both halves back to the pool) and meshes (every slab independently). Serial and parallel
/// runs give identical meshes. A stop requested on render()'s stop token ends the frame within
/// milliseconds (meshing polls it every few thousand insertions); render() returns only once no task of
/// the frame is running.
///
/// Re-use: slabs and meshes depend only on the view rotation, the eye position (perspective only), the
/// volume, the clip box and the slicing and boundary settings. A frame that changes none of these (a new
/// transfer function, a zoom or pan of an orthographic camera, a change of view angle, window size or
/// background) re-delivers the previous frame's meshes; a new field re-reads the values into them.
/// Transfer-function culling is recomputed only when the opacity (TransferTable::opacityKey) or the field
/// changes.
///
/// Memory: the slab storage kept for re-use follows the level drawn (retainedMeshBytes()), and with glibc the
/// first pipeline sets the process's mmap threshold to 256 KiB, so that the large buffers of a fine level go
/// back to the system when a coarser one replaces them (tests/bench/soak_bench).
///
/// Not thread-safe: one render() at a time, and the setters only between frames.
class FramePipeline {
  public:
    FramePipeline();
    ~FramePipeline();
    FramePipeline(const FramePipeline&) = delete;
    FramePipeline& operator=(const FramePipeline&) = delete;

    /// The volume to draw (shared: a hierarchy level, say) and the index of the field whose values the
    /// meshes carry. Drops the cached meshes when the volume changes. Throws RangeError for a null volume
    /// or a field index outside [0, fields).
    void setVolume(std::shared_ptr<const Volume> volume, std::size_t field = 0);
    /// Selects another field of the current volume; the meshes are kept. Throws RangeError as setVolume().
    void setField(std::size_t field);
    /// Throws RangeError as PipelineSettings::validate().
    void setSettings(const PipelineSettings& settings);
    /// The table whose opacity decides transfer-function culling; null disables culling.
    void setTransferTable(std::shared_ptr<const TransferTable> table);

    const PipelineSettings& settings() const { return m_settings; }
    const std::shared_ptr<const Volume>& volume() const { return m_volume; }

    /// Renders one frame for `camera`: beginFrame, the visible slabs back to front, endFrame, all on the
    /// calling thread. Returns the frame's counts and times; FrameStats::complete is false when `stop` was
    /// requested before the frame was done (the consumer then got endFrame(false)). Exceptions from the
    /// consumer or the pipeline propagate after every task has stopped.
    /// Throws RangeError for an invalid camera and Error when no volume is set.
    FrameStats render(const Camera& camera, SlabConsumer& consumer, std::stop_token stop = {});

    /// Drops the cached slabs and meshes (the next frame re-meshes), e.g. after editing the volume.
    void invalidate();

    /// The view-space points of the last built frame, as the slicer left them (for tests and diagnostics;
    /// see releaseWorkingMemory()).
    const ViewPoints& viewPoints() const { return m_points; }
    /// The slabs of the last complete frame, back to front, empty ones included; empty after a cancelled
    /// build. After a re-sliced frame, with viewPoints() they satisfy isValid(points, slabs,
    /// settings().slicing). After a coherent frame they are the kept slabs, in delivery order, with their
    /// ranges moved by their points' mean depth: the ranges may overlap and the points stray outside them.
    std::vector<Slab> slabs() const;

    /// Bytes the slab storage (meshes and culled triangles, kept for re-use) holds between frames. After a
    /// frame that meshed, at most about twice what that frame's slabs need, plus 64 KiB per buffer: it follows
    /// the level drawn, not the largest frame ever drawn.
    std::size_t retainedMeshBytes() const;

    /// Frees what re-using the last frame's meshes does not need: the view-space coordinates and values of
    /// its points (16 bytes per point; the source indices stay, a new field reads its values through them).
    /// The next frame that re-meshes allocates them again. For a caller about to be idle (the viewport, once
    /// it has drawn what was asked). viewPoints() holds only `index` afterwards.
    void releaseWorkingMemory();

    /// Tasks of this pipeline's pool still queued or running; 0 between frames.
    std::size_t busyTasks() const;

  private:
    struct Node;
    struct Record;
    struct Frame;
    struct GeometryKey {
        const Volume* volume = nullptr;
        glm::dmat3 rotation{0.0};
        Projection projection = Projection::Orthographic;
        glm::dvec3 eye{0.0}; ///< compared for perspective only
        SlicingParameters slicing;
        BoundaryMode boundary = BoundaryMode::Hull;
        bool coverSlabDepth = false;
        std::optional<Bounds> clipBox;
    };

    /// The last re-sliced frame whose slab assignment coherent frames keep.
    struct Anchor {
        bool valid = false;
        glm::dmat3 rotation{1.0};
        glm::dvec3 centre{0.0}; ///< perspective: the orbit's centre and radius
        double distance = 0.0;
        bool preferOrdered = false; ///< a repair fell back on too many slabs since
    };

    bool sameGeometry(const GeometryKey& a, const GeometryKey& b) const;
    /// Whether a frame with `key` and `camera` may keep the anchor's slabs; sets the accumulated rotation
    /// and the step since the last frame (degrees).
    bool canCohere(const GeometryKey& key, const Camera& camera, double& accumulated, double& step) const;
    /// Returns false, having delivered nothing, when the points no longer fit the kept slabs (a perspective
    /// near plane); the caller then re-slices.
    bool coherentFrame(Frame& frame, SlabConsumer& consumer, FrameStats& stats, bool repair);
    void remeshSlab(Frame& frame, Record& record, bool repair);
    void projectSlab(const Frame& frame, const Record& record, std::vector<glm::vec2>& out) const;
    /// The frame's effective box (data or clip box) in view space: sets frame.hasBox and frame.corners and
    /// returns the box's z range (relative to the frame origin; empty range without a box).
    std::pair<double, double> placeBox(Frame& frame) const;
    void buildMeshes(Frame& frame, SlabConsumer& consumer, FrameStats& stats);
    void deliverCached(Frame& frame, SlabConsumer& consumer, FrameStats& stats);
    /// The slab's bounding polygon on its mid-plane for the nearest and transparent modes (empty for hull):
    /// the box's cut there, or with coverSlabDepth the box within the slab's depth seen along the view rays.
    void boundingPolygon(const Frame& frame, const Record& record, std::vector<glm::vec2>& out) const;
    void meshSlab(Frame& frame, Record& record);
    void cullSlab(Record& record) const;
    void readValues(Record& record) const;
    Record& newRecord();
    /// Drops the records the last build did not use and the spare capacity beyond the rule above; returns
    /// retainedMeshBytes().
    std::size_t trimRecords();
    WorkerPool* pool();

    std::shared_ptr<const Volume> m_volume;
    std::size_t m_field = 0;
    PipelineSettings m_settings;
    std::shared_ptr<const TransferTable> m_table;

    ViewPoints m_points; ///< reused every frame
    std::vector<std::unique_ptr<Record>> m_records; ///< slab storage, reused frame to frame
    std::size_t m_recordsUsed = 0;
    std::vector<Record*> m_order; ///< the last complete frame's slabs, back to front
    std::optional<GeometryKey> m_cachedGeometry;
    std::size_t m_cachedField = 0;
    std::uint64_t m_cachedOpacityKey = 0;
    bool m_cachedCulling = false;
    bool m_cachedCoherent = false; ///< the cached meshes are a coherent frame's
    double m_rootFar = 0.0, m_rootNear = 0.0; ///< the cached frame's depth range, for re-delivery
    Anchor m_anchor;
    glm::dmat3 m_lastRotation{1.0}; ///< the last complete frame's
    std::unique_ptr<WorkerPool> m_pool;
};

} // namespace slabcast
