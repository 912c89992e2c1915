// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/frame_pipeline.h"

#include "data/error.h"
#include "pipeline/plane_box_polygon.h"
#include "pipeline/transform.h"
#include "pipeline/worker_pool.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <tuple>

#if defined(__GLIBC__)
#include <malloc.h> // malloc_trim
#endif

namespace slabcast {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

Bounds intersect(const Bounds& a, const Bounds& b) {
    Bounds r;
    r.min = glm::max(a.min, b.min);
    r.max = glm::min(a.max, b.max);
    return r;
}

bool sameBounds(const std::optional<Bounds>& a, const std::optional<Bounds>& b) {
    if (a.has_value() != b.has_value()) return false;
    return !a || (a->min == b->min && a->max == b->max);
}

bool sameSlicing(const SlicingParameters& a, const SlicingParameters& b) {
    return a.maxPointsPerSlab == b.maxPointsPerSlab && a.maxDepth == b.maxDepth &&
           a.targetSlabCount == b.targetSlabCount;
}

// Per-thread buffers of the meshing stage, grown to the largest slab and then reused.
struct MeshScratch {
    std::vector<glm::vec2> points;
    std::vector<glm::vec2> polygon;
};

MeshScratch& meshScratch() {
    thread_local MeshScratch scratch;
    return scratch;
}

// A slab record keeps its vectors' capacity for the next frame, but only as much spare room as it uses
// (and at least this much): otherwise, going back and forth between a coarse and the finest level, every
// record creeps up to the largest slab it was ever handed (the soak measured +60 MiB over 2,000 frames).
constexpr std::size_t kRecordSlackBytes = 64 * 1024;

// Freed slab storage beyond which the pages go back to the system at once (glibc).
constexpr std::size_t kTrimToSystemBytes = 16 * 1024 * 1024;

template <typename T>
std::size_t trimCapacity(std::vector<T>& v) {
    const std::size_t spare = (v.capacity() - v.size()) * sizeof(T);
    if (spare > std::max(kRecordSlackBytes, v.size() * sizeof(T))) v.shrink_to_fit();
    return v.capacity() * sizeof(T);
}

std::size_t meshCapacityBytes(const SlabMesh& mesh) {
    return mesh.positions.capacity() * sizeof(glm::vec2) + mesh.values.capacity() * sizeof(float) +
           (mesh.triangles.capacity() + mesh.polygonNearest.capacity()) * sizeof(std::uint32_t);
}

} // namespace

void PipelineSettings::validate() const {
    slicing.validate();
    if (threads < 0 || threads > 256)
        throw RangeError("pipeline thread count " + std::to_string(threads) + " outside [0, 256]");
    if (clipBox && clipBox->isEmpty())
        throw RangeError("clip box is inverted: every minimum must be at most its maximum");
    if (!(coherentMaxDegrees >= 0.0 && coherentMaxDegrees <= 90.0))
        throw RangeError("coherent frames' rotation bound " + std::to_string(coherentMaxDegrees) +
                         " degrees outside [0, 90]");
    if (!(repairMaxStepDegrees >= 0.0 && repairMaxStepDegrees <= 90.0))
        throw RangeError("edge-flip repair step bound " + std::to_string(repairMaxStepDegrees) +
                         " degrees outside [0, 90]");
}

// A slab's mesh as the pipeline keeps it between frames. Culling partitions `mesh.triangles` in place: the
// first `visibleIndices` are the visible triangles (in the mesher's order), the culled ones follow, so a
// re-cull needs no second list. Consumers may keep a lease on it (MeshedSlab::owner); while one is held the
// pipeline never writes into it again but works on a fresh copy (copy on write), so the viewport composites
// the very buffers the pipeline meshed instead of copies.
struct SlabStorage {
    SlabMesh mesh;
    std::size_t visibleIndices = 0;
    mutable std::atomic<int> leases{0}; ///< MeshedSlab::owner handles alive; released by any thread

    bool leased() const { return leases.load(std::memory_order_acquire) != 0; }
};

// One slab's record, kept from frame to frame so that its storage keeps its capacity.
struct FramePipeline::Record {
    Slab slab;
    double planeZ = 0.0;
    // The re-sliced frame's cell, plane and mean point depth: a coherent frame moves all three by the
    // points' new mean depth minus anchorMean.
    double anchorFar = 0.0, anchorNear = 0.0, anchorPlane = 0.0, anchorMean = 0.0;
    std::shared_ptr<SlabStorage> storage = std::make_shared<SlabStorage>();
    std::size_t culled = 0;

    const SlabMesh& mesh() const { return storage->mesh; }
    /// The storage to write into: the current one, or a fresh one while a consumer holds a lease on it
    /// (with the current contents when `keep`).
    SlabStorage& writable(bool keep) {
        if (storage->leased()) {
            auto fresh = std::make_shared<SlabStorage>();
            if (keep) {
                fresh->mesh = storage->mesh;
                fresh->visibleIndices = storage->visibleIndices;
            }
            storage = std::move(fresh);
        }
        return *storage;
    }
};

// A node of this frame's halving tree. `state` and the links are guarded by Frame::mutex.
struct FramePipeline::Node {
    enum class State { Pending, Split, Leaf };
    Slab slab;
    State state = State::Pending;
    Node* back = nullptr;
    Node* front = nullptr;
    Record* record = nullptr;
};

struct FramePipeline::Frame {
    FrameInfo info;
    bool serial = true;
    std::array<glm::dvec3, 8> corners{}; ///< the effective box, view space relative to info.origin
    bool hasBox = false;
    std::size_t maxPoints = 0;
    int maxDepth = 0;
    bool spatial = false;     ///< re-slicing for coherent frames: put each slab's points in spatial order
    bool nearDropped = false; ///< the perspective near plane dropped points (no coherent frames then)
    std::size_t repaired = 0, ordered = 0, fallback = 0; ///< coherent frame, guarded by mutex

    std::stop_source stopSource; ///< requested by the caller's token, a failure, or the consumer
    std::mutex mutex;
    std::condition_variable_any changed;
    std::size_t outstanding = 0;
    const Node* awaited = nullptr; ///< the node the consumer waits for; only its change wakes the consumer
    std::exception_ptr error;
    std::deque<Node> nodes; ///< stable addresses
    double sliceSeconds = 0.0;
    double meshSeconds = 0.0;
    double cullSeconds = 0.0;

    bool stopped() const { return stopSource.stop_requested(); }
    /// Blocks until no task of the frame is queued or running.
    void waitForTasks() {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return outstanding == 0; });
    }
};

FramePipeline::FramePipeline() = default;
FramePipeline::~FramePipeline() = default;

void FramePipeline::setVolume(std::shared_ptr<const Volume> volume, std::size_t field) {
    if (!volume) throw RangeError("the pipeline's volume must not be null");
    if (field >= volume->fields.size())
        throw RangeError("field index " + std::to_string(field) + " outside [0, " +
                         std::to_string(volume->fields.size()) + ")");
    if (volume != m_volume) invalidate();
    m_volume = std::move(volume);
    m_field = field;
}

void FramePipeline::setField(std::size_t field) {
    if (!m_volume) throw RangeError("setField: no volume is set");
    if (field >= m_volume->fields.size())
        throw RangeError("field index " + std::to_string(field) + " outside [0, " +
                         std::to_string(m_volume->fields.size()) + ")");
    m_field = field;
}

void FramePipeline::setSettings(const PipelineSettings& settings) {
    settings.validate();
    m_settings = settings;
}

void FramePipeline::setTransferTable(std::shared_ptr<const TransferTable> table) {
    m_table = std::move(table);
}

void FramePipeline::invalidate() {
    m_cachedGeometry.reset();
    m_order.clear();
    m_anchor.valid = false;
    m_cachedCoherent = false;
}

std::vector<Slab> FramePipeline::slabs() const {
    std::vector<Slab> out;
    out.reserve(m_order.size());
    for (const Record* r : m_order)
        out.push_back(r->slab);
    return out;
}

void FramePipeline::releaseWorkingMemory() {
    std::vector<float>().swap(m_points.x);
    std::vector<float>().swap(m_points.y);
    std::vector<float>().swap(m_points.z);
    std::vector<float>().swap(m_points.value);
}

std::size_t FramePipeline::busyTasks() const {
    return m_pool ? m_pool->busy() : 0;
}

WorkerPool* FramePipeline::pool() {
    const int wanted =
        m_settings.threads > 0 ? m_settings.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    if (wanted == 1) return nullptr;
    if (!m_pool || m_pool->threadCount() != wanted) m_pool = std::make_unique<WorkerPool>(wanted);
    return m_pool.get();
}

std::size_t FramePipeline::trimRecords() {
    const std::size_t before = retainedMeshBytes();
    m_records.resize(m_recordsUsed); // records beyond the last build's hold only stale slabs
    std::size_t bytes = 0;
    for (const auto& r : m_records) {
        SlabMesh& mesh = r->storage->mesh;
        if (r->storage->leased()) { // a consumer reads it: leave it alone (it was filled to size, see meshSlab)
            bytes += meshCapacityBytes(mesh);
            continue;
        }
        bytes += trimCapacity(mesh.positions) + trimCapacity(mesh.values) + trimCapacity(mesh.triangles) +
                 trimCapacity(mesh.polygonNearest);
    }
#if defined(__GLIBC__)
    // glibc keeps the freed meshes of a large level in its heaps, and they fragment as levels alternate: the
    // soak's resident memory crept up by 11 MiB over 9,000 frames with the heap in use flat. Hand the pages
    // back when a level change freed a lot (once per such change).
    if (before > bytes + kTrimToSystemBytes) malloc_trim(0);
#endif
    return bytes;
}

std::size_t FramePipeline::retainedMeshBytes() const {
    std::size_t bytes = 0;
    for (const auto& r : m_records)
        bytes += meshCapacityBytes(r->storage->mesh);
    return bytes;
}

FramePipeline::Record& FramePipeline::newRecord() {
    if (m_recordsUsed == m_records.size()) m_records.push_back(std::make_unique<Record>());
    return *m_records[m_recordsUsed++];
}

bool FramePipeline::sameGeometry(const GeometryKey& a, const GeometryKey& b) const {
    if (a.volume != b.volume || a.projection != b.projection || a.boundary != b.boundary ||
        a.coverSlabDepth != b.coverSlabDepth)
        return false;
    if (!sameSlicing(a.slicing, b.slicing) || !sameBounds(a.clipBox, b.clipBox)) return false;
    // Recomputing the view matrix after a pan can change the rotation in its last bits; such a rotation is
    // the same view for every purpose (1e-12 of the data's extent).
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            if (std::abs(a.rotation[c][r] - b.rotation[c][r]) > 1e-12) return false;
    if (a.projection == Projection::Perspective) {
        const double scale = std::max(1.0, m_volume->bounds().diagonal());
        if (glm::length(a.eye - b.eye) > 1e-12 * scale) return false;
    }
    return true;
}

void FramePipeline::cullSlab(Record& record) const {
    record.culled = 0;
    if (!m_settings.transferFunctionCulling || !m_table) {
        // Every triangle is visible, in whatever order an earlier cull left them.
        if (record.storage->visibleIndices != record.mesh().triangles.size())
            record.writable(true).visibleIndices = record.mesh().triangles.size();
        return;
    }
    SlabStorage& storage = record.writable(true);
    std::vector<std::uint32_t>& tris = storage.mesh.triangles;
    // The zero-opacity run of every vertex once, then three compares per triangle: the same answer as
    // TransferTable::invisible() over the triangle's value range, at a fraction of the cost.
    thread_local std::vector<std::int32_t> runs;
    const std::vector<float>& v = storage.mesh.values;
    runs.resize(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
        runs[i] = m_table->zeroRun(v[i]);
    // Partition in place, visible triangles first and in their order.
    std::size_t kept = 0;
    for (std::size_t t = 0; t < tris.size(); t += 3) {
        if (TransferTable::sameZeroRun(runs[tris[t]], runs[tris[t + 1]], runs[tris[t + 2]])) {
            ++record.culled;
        } else {
            if (kept != t) {
                std::swap(tris[kept], tris[t]);
                std::swap(tris[kept + 1], tris[t + 1]);
                std::swap(tris[kept + 2], tris[t + 2]);
            }
            kept += 3;
        }
    }
    storage.visibleIndices = kept;
}

void FramePipeline::readValues(Record& record) const {
    const std::vector<float>& field = m_volume->fields[m_field].values;
    SlabMesh& mesh = record.writable(true).mesh;
    const std::size_t begin = record.slab.begin;
    for (std::size_t i = 0; i < mesh.dataVertexCount; ++i)
        mesh.values[i] = pipelineValue(field[m_points.index[begin + i]]);
    for (std::size_t j = 0; j < mesh.polygonNearest.size(); ++j) {
        const std::uint32_t k = mesh.polygonNearest[j];
        mesh.values[mesh.dataVertexCount + j] =
            k == SlabMesh::kNoPoint ? std::numeric_limits<float>::quiet_NaN() : pipelineValue(field[m_points.index[begin + k]]);
    }
}

void FramePipeline::projectSlab(const Frame& frame, const Record& record, std::vector<glm::vec2>& out) const {
    const Slab& slab = record.slab;
    const std::size_t n = slab.size();
    out.resize(n);
    const float* x = m_points.x.data() + slab.begin;
    const float* y = m_points.y.data() + slab.begin;
    const float* z = m_points.z.data() + slab.begin;
    if (frame.info.camera.projection == Projection::Orthographic) {
        for (std::size_t i = 0; i < n; ++i)
            out[i] = {x[i], y[i]};
    } else {
        // Along the ray through the eye to the plane: absolute p * planeZ / p.z, in double, then back to
        // coordinates relative to the frame origin.
        const glm::dvec3 o = frame.info.origin;
        const double plane = o.z + record.planeZ;
        for (std::size_t i = 0; i < n; ++i) {
            const double s = plane / (o.z + double(z[i]));
            out[i] = {float((o.x + double(x[i])) * s - o.x), float((o.y + double(y[i])) * s - o.y)};
        }
    }
}

namespace {

// Permutes the slab [begin, begin + order.size()) of `p` and `projected` so that the point at order[k] moves
// to position k.
void permuteSlab(ViewPoints& p, std::size_t begin, std::span<const std::uint32_t> order,
                 std::vector<glm::vec2>& projected) {
    thread_local std::vector<float> tmp;
    thread_local std::vector<std::uint32_t> tmpIndex;
    thread_local std::vector<glm::vec2> tmpProjected;
    const std::size_t n = order.size();
    const auto apply = [&](auto& array, auto& buffer) {
        buffer.resize(n);
        for (std::size_t k = 0; k < n; ++k)
            buffer[k] = array[begin + order[k]];
        std::copy(buffer.begin(), buffer.end(), array.begin() + std::ptrdiff_t(begin));
    };
    apply(p.x, tmp);
    apply(p.y, tmp);
    apply(p.z, tmp);
    apply(p.value, tmp);
    apply(p.index, tmpIndex);
    tmpProjected.resize(n);
    for (std::size_t k = 0; k < n; ++k)
        tmpProjected[k] = projected[order[k]];
    projected.swap(tmpProjected);
}

double meanZ(const ViewPoints& p, const Slab& slab) {
    double sum = 0.0;
    for (std::size_t i = slab.begin; i < slab.end; ++i)
        sum += p.z[i];
    return slab.empty() ? 0.0 : sum / double(slab.size());
}

} // namespace

namespace {

// The convex hull of `points`, counter-clockwise, without duplicates or collinear vertices (monotone chain).
std::vector<glm::dvec2> convexHull2d(std::vector<glm::dvec2> points) {
    std::sort(points.begin(), points.end(), [](const glm::dvec2& a, const glm::dvec2& b) {
        return a.x < b.x || (a.x == b.x && a.y < b.y);
    });
    if (points.size() < 3) return points;
    const auto cross = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<glm::dvec2> hull(2 * points.size());
    std::size_t k = 0;
    for (const glm::dvec2& p : points) { // lower chain
        while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
        hull[k++] = p;
    }
    for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) { // upper chain
        while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
        hull[k++] = points[i];
    }
    hull.resize(k - 1);
    return hull;
}

} // namespace

void FramePipeline::boundingPolygon(const Frame& frame, const Record& record, std::vector<glm::vec2>& out) const {
    out.clear();
    if (m_settings.boundary == BoundaryMode::Hull || !frame.hasBox) return;
    if (!m_settings.coverSlabDepth) {
        for (const glm::dvec2& p : planeBoxPolygon(frame.corners, record.planeZ)) out.emplace_back(p);
        return;
    }
    // The box within [zFar, zNear]: its cuts at both planes and the corners between them, each projected onto
    // the mid-plane along its view ray (as projectSlab projects the points).
    const Slab& slab = record.slab;
    std::vector<glm::dvec3> solid;
    for (const double z : {slab.zFar, slab.zNear})
        for (const glm::dvec2& p : planeBoxPolygon(frame.corners, z)) solid.emplace_back(p, z);
    for (const glm::dvec3& c : frame.corners)
        if (c.z > slab.zFar && c.z < slab.zNear) solid.push_back(c);
    std::vector<glm::dvec2> onPlane;
    const glm::dvec3 o = frame.info.origin;
    const bool perspective = frame.info.camera.projection == Projection::Perspective;
    const double plane = o.z + record.planeZ;
    for (const glm::dvec3& q : solid) {
        if (!perspective) {
            onPlane.emplace_back(q.x, q.y);
            continue;
        }
        const double zq = o.z + q.z;
        if (!(zq < 0.0)) continue; // at or behind the eye (the first slab ends at the near plane)
        const double s = plane / zq;
        onPlane.emplace_back((o.x + q.x) * s - o.x, (o.y + q.y) * s - o.y);
    }
    for (const glm::dvec2& p : convexHull2d(std::move(onPlane))) out.emplace_back(p);
}

void FramePipeline::meshSlab(Frame& frame, Record& record) {
    const Slab& slab = record.slab;
    record.planeZ = 0.5 * (slab.zFar + slab.zNear);
    record.anchorFar = slab.zFar;
    record.anchorNear = slab.zNear;
    record.anchorPlane = record.planeZ;
    record.anchorMean = meanZ(m_points, slab);
    record.culled = 0;
    SlabStorage& storage = record.writable(false);
    storage.visibleIndices = 0;
    if (slab.empty()) {
        // Nothing in any boundary mode: the polygon alone carries no value (NaN, transparent).
        triangulateSlab({}, {}, {}, BoundaryMode::Hull, storage.mesh);
        return;
    }
    const auto t0 = Clock::now();
    MeshScratch& scratch = meshScratch();
    const std::size_t n = slab.size();
    projectSlab(frame, record, scratch.points);
    boundingPolygon(frame, record, scratch.polygon);
    const std::span<const float> values(m_points.value.data() + slab.begin, n);
    bool done = false;
    if (frame.spatial) {
        // For the coherent frames to come: the slab's points in CGAL's spatial order, once, in place, so
        // that they can be inserted in index order (from the previous point's face) without a sort and a
        // kept mesh refers to them by position. The sort is the one triangulateSlab would do anyway.
        std::vector<std::uint32_t> order = spatialOrder(scratch.points);
        if (order.size() == n) { // every projected point finite (always, but cheap to honour)
            permuteSlab(m_points, slab.begin, order, scratch.points);
            done = triangulateSlabInOrder(scratch.points, values, scratch.polygon, m_settings.boundary, {},
                                          storage.mesh, frame.stopSource.get_token());
        } else {
            done = triangulateSlab(scratch.points, values, scratch.polygon, m_settings.boundary, storage.mesh,
                                   frame.stopSource.get_token());
        }
    } else {
        done = triangulateSlab(scratch.points, values, scratch.polygon, m_settings.boundary, storage.mesh,
                               frame.stopSource.get_token());
    }
    const double meshed = secondsSince(t0);
    if (!done) return;
    const auto t1 = Clock::now();
    cullSlab(record);
    const double culled = secondsSince(t1);
    std::lock_guard lock(frame.mutex);
    frame.meshSeconds += meshed;
    frame.cullSeconds += culled;
}

void FramePipeline::remeshSlab(Frame& frame, Record& record, bool repair) {
    record.culled = 0;
    if (record.slab.empty()) return; // empty since the re-slice: its (empty) mesh stays
    const auto t0 = Clock::now();
    MeshScratch& scratch = meshScratch();
    const Slab& slab = record.slab;
    projectSlab(frame, record, scratch.points);
    boundingPolygon(frame, record, scratch.polygon);
    const std::span<const float> values(m_points.value.data() + slab.begin, slab.size());
    const std::span<const std::uint32_t> inIndexOrder; // the points are in spatial order (meshSlab)
    bool done = false;
    bool repaired = false;
    if (repair) {
        // The repair edits the previous mesh: a copy of it while a consumer holds it.
        SlabStorage& storage = record.writable(true);
        storage.visibleIndices = 0;
        SlabRepairStats st;
        done = repairSlabMesh(scratch.points, values, {}, BoundaryMode::Hull, storage.mesh, &st,
                              frame.stopSource.get_token(), &inIndexOrder);
        repaired = st.outcome == SlabRepair::Flipped;
    } else {
        SlabStorage& storage = record.writable(false);
        storage.visibleIndices = 0;
        done = triangulateSlabInOrder(scratch.points, values, scratch.polygon, m_settings.boundary, inIndexOrder,
                                      storage.mesh, frame.stopSource.get_token());
    }
    const double meshed = secondsSince(t0);
    if (!done) return;
    const auto t1 = Clock::now();
    cullSlab(record);
    const double culled = secondsSince(t1);
    std::lock_guard lock(frame.mutex);
    frame.meshSeconds += meshed;
    frame.cullSeconds += culled;
    if (!repair) ++frame.ordered;
    else if (repaired) ++frame.repaired;
    else ++frame.fallback;
}

FrameStats FramePipeline::render(const Camera& camera, SlabConsumer& consumer, std::stop_token stop) {
    const auto t0 = Clock::now();
    if (!m_volume) throw Error("render: no volume is set");
    FrameStats stats;
    Frame frame;
    frame.info.camera = camera;
    frame.info.view = camera.viewMatrix(); // validates
    frame.info.origin = glm::dvec3(frame.info.view * glm::dvec4(m_volume->origin, 1.0));
    frame.info.bounds = m_volume->bounds();
    frame.info.clipBox = m_settings.clipBox;
    const Bounds box =
        m_settings.clipBox ? intersect(m_volume->bounds(), *m_settings.clipBox) : m_volume->bounds();
    frame.info.depth = camera.nearFar(box);
    WorkerPool* workers = m_volume->pointCount() >= m_settings.parallelMinPoints ? pool() : nullptr;
    frame.serial = workers == nullptr;
    stats.threads = workers ? workers->threadCount() : 1;
    const std::stop_callback forward(stop, [&frame] { frame.stopSource.request_stop(); });

    GeometryKey key;
    key.volume = m_volume.get();
    key.rotation = glm::dmat3(frame.info.view);
    key.projection = camera.projection;
    key.eye = camera.eye;
    key.slicing = m_settings.slicing;
    key.boundary = m_settings.boundary;
    key.coverSlabDepth = m_settings.coverSlabDepth;
    key.clipBox = m_settings.clipBox;
    // A coherent frame's meshes are for navigation: with coherent frames off (the user stopped), re-slice.
    const bool reuse = m_cachedGeometry && sameGeometry(*m_cachedGeometry, key) &&
                       (!m_cachedCoherent || m_settings.coherentFrames);
    double accumulated = 0.0, step = 0.0;
    const bool cohere = !reuse && canCohere(key, camera, accumulated, step);
    bool coherent = false;

    consumer.beginFrame(frame.info);
    try {
        if (reuse) {
            deliverCached(frame, consumer, stats);
        } else {
            if (cohere) {
                // (A step of exactly the bound, as a scripted drag makes it, comes out a few ulps above.)
                const bool repair = m_settings.boundary == BoundaryMode::Hull &&
                                    step <= m_settings.repairMaxStepDegrees + 1e-9 && !m_anchor.preferOrdered;
                coherent = coherentFrame(frame, consumer, stats, repair);
            }
            if (!coherent) {
                frame.spatial = m_settings.coherentFrames;
                buildMeshes(frame, consumer, stats);
            }
        }
    } catch (...) {
        frame.stopSource.request_stop();
        frame.waitForTasks();
        if (m_pool) m_pool->waitIdle();
        invalidate();
        throw;
    }
    if (m_pool) m_pool->waitIdle(); // the tasks' last instructions too: nothing of this frame runs on
    stats.complete = !frame.stopped();
    // A cancelled delivery of cached meshes leaves them intact; a cancelled build does not.
    if (stats.complete && !reuse) trimRecords();
    if (stats.complete || reuse) {
        m_cachedGeometry = key;
        m_cachedField = m_field;
        m_cachedOpacityKey = m_table ? m_table->opacityKey() : 0;
        m_cachedCulling = m_settings.transferFunctionCulling && m_table;
        m_lastRotation = key.rotation;
        if (!reuse) m_cachedCoherent = coherent;
        if (!reuse && !coherent) {
            // The slab assignment coherent frames may keep: spatially ordered slabs, no near-plane drops.
            m_anchor = Anchor{};
            m_anchor.valid = frame.spatial && !frame.nearDropped;
            m_anchor.rotation = key.rotation;
            m_anchor.centre = camera.centre;
            m_anchor.distance = camera.distance();
        }
        if (coherent) {
            const std::size_t repairs = frame.repaired + frame.fallback;
            if (repairs > 0 && 4 * frame.fallback > repairs) m_anchor.preferOrdered = true;
        }
    } else {
        invalidate();
    }
    consumer.endFrame(stats.complete);
    stats.reusedMeshes = reuse;
    stats.coherent = coherent;
    stats.coherentDegrees = coherent ? accumulated : 0.0;
    stats.repairedSlabs = frame.repaired;
    stats.orderedSlabs = frame.ordered;
    stats.fallbackSlabs = frame.fallback;
    stats.sliceSeconds = frame.sliceSeconds;
    stats.meshSeconds = frame.meshSeconds;
    stats.cullSeconds = frame.cullSeconds;
    stats.totalSeconds = secondsSince(t0);
    return stats;
}

namespace {

// Hands the slabs to the consumer in order. Slabs without points (a halving that put every point in the
// other half, e.g. a layer of a structured grid) draw nothing, but the data fills their depth too: each
// slab that has points takes over the empty ones around it, up to the middle of the gap to its neighbour
// (and to the first slab's back and the last slab's front), so the thicknesses of the delivered slabs add up
// to the whole depth and the opacity integral loses nothing. That needs the next slab with points before a
// slab is handed on: delivery runs one such slab behind. The mesh stays on its own mid-plane.
template <typename Record>
class Deliverer {
  public:
    Deliverer(SlabConsumer& consumer, FrameStats& stats, double rootFar, double rootNear)
        : m_consumer(consumer), m_stats(stats), m_heldFar(rootFar), m_rootNear(rootNear) {}

    void add(const Record& r) {
        ++m_stats.slabs;
        m_stats.duplicatePoints += r.mesh().duplicatePoints;
        m_stats.culledTriangles += r.culled;
        if (r.slab.empty()) {
            ++m_stats.emptySlabs;
            return;
        }
        if (m_held) {
            // Monotone even where a coherent frame's moved slabs overlap (no-op for a fresh slicing).
            const double boundary = std::max(m_heldFar, 0.5 * (m_held->slab.zNear + r.slab.zFar));
            emit(*m_held, m_heldFar, boundary);
            m_heldFar = boundary;
        }
        m_held = &r;
    }

    void finish() {
        if (m_held) emit(*m_held, m_heldFar, std::max(m_heldFar, m_rootNear));
        m_held = nullptr;
    }

  private:
    void emit(const Record& r, double zFar, double zNear) {
        const SlabStorage& storage = *r.storage;
        if (storage.visibleIndices == 0) {
            if (r.culled > 0) ++m_stats.culledSlabs;
            return;
        }
        MeshedSlab m;
        m.order = m_stats.deliveredSlabs;
        m.zFar = zFar;
        m.zNear = zNear;
        m.planeZ = r.planeZ;
        m.thickness = zNear - zFar;
        m.positions = storage.mesh.positions;
        m.values = storage.mesh.values;
        m.triangles = std::span(storage.mesh.triangles).first(storage.visibleIndices);
        m.culledTriangles = r.culled;
        // A lease: the storage stays alive, and unchanged by later frames, while the consumer holds it.
        storage.leases.fetch_add(1, std::memory_order_relaxed);
        m.owner = std::shared_ptr<const void>(&storage.mesh, [keep = r.storage](const void*) {
            keep->leases.fetch_sub(1, std::memory_order_release);
        });
        const auto t0 = Clock::now();
        m_consumer.consumeSlab(m);
        m_stats.consumeSeconds += secondsSince(t0);
        ++m_stats.deliveredSlabs;
        m_stats.triangles += storage.visibleIndices / 3;
    }

    SlabConsumer& m_consumer;
    FrameStats& m_stats;
    const Record* m_held = nullptr;
    double m_heldFar;
    double m_rootNear;
};

} // namespace

std::pair<double, double> FramePipeline::placeBox(Frame& frame) const {
    const Bounds box =
        m_settings.clipBox ? intersect(m_volume->bounds(), *m_settings.clipBox) : m_volume->bounds();
    frame.hasBox = !box.isEmpty();
    double zLo = std::numeric_limits<double>::infinity(), zHi = -zLo;
    if (frame.hasBox) {
        const glm::dmat3 rotation(frame.info.view);
        const std::array<glm::dvec3, 8> corners = boxCorners(box.min, box.max);
        for (std::size_t i = 0; i < 8; ++i) {
            frame.corners[i] = rotation * (corners[i] - m_volume->origin);
            zLo = std::min(zLo, frame.corners[i].z);
            zHi = std::max(zHi, frame.corners[i].z);
        }
    }
    return {zLo, zHi};
}

void FramePipeline::buildMeshes(Frame& frame, SlabConsumer& consumer, FrameStats& stats) {
    invalidate();
    m_recordsUsed = 0;
    const auto t0 = Clock::now();
    transformToView(*m_volume, m_volume->fields[m_field], frame.info.camera, m_points, m_settings.clipBox,
                    frame.serial ? nullptr : m_pool.get());
    stats.clippedPoints = m_points.clipped + m_points.nonFinite;

    double zLo = 0.0, zHi = 0.0;
    std::tie(zLo, zHi) = placeBox(frame);
    // A perspective eye sees only what lies beyond its near plane: drop the points in front of it, and
    // end the first slab there.
    if (frame.info.camera.projection == Projection::Perspective) {
        const double limit = -frame.info.depth.nearDistance - frame.info.origin.z;
        zHi = std::min(zHi, limit);
        std::size_t kept = 0;
        for (std::size_t i = 0; i < m_points.size(); ++i) {
            if (!(double(m_points.z[i]) <= limit)) continue;
            if (kept != i) {
                m_points.x[kept] = m_points.x[i];
                m_points.y[kept] = m_points.y[i];
                m_points.z[kept] = m_points.z[i];
                m_points.index[kept] = m_points.index[i];
                m_points.value[kept] = m_points.value[i];
            }
            ++kept;
        }
        stats.clippedPoints += m_points.size() - kept;
        frame.nearDropped = kept < m_points.size();
        m_points.resize(kept);
    }
    for (float z : m_points.z) {
        zLo = std::min(zLo, double(z));
        zHi = std::max(zHi, double(z));
    }
    stats.points = m_points.size();
    stats.transformSeconds = secondsSince(t0);
    m_rootFar = zLo;
    m_rootNear = zHi;
    if (m_points.empty()) return;

    frame.maxPoints = effectiveMaxPointsPerSlab(m_settings.slicing, m_points.size());
    frame.maxDepth = m_settings.slicing.maxDepth;
    frame.nodes.emplace_back();
    Node* root = &frame.nodes.back();
    root->slab = Slab{0, m_points.size(), zLo, zHi, zHi - zLo, 0};

    WorkerPool* workers = frame.serial ? nullptr : m_pool.get();
    // Runs `task` as one of the frame's tasks: inline (serial) or on the pool. A throwing task stops the
    // frame; its exception is rethrown by render().
    std::function<void(Node*)> slice;
    const auto spawn = [&](Node* node) {
        {
            std::lock_guard lock(frame.mutex);
            ++frame.outstanding;
        }
        auto run = [&frame, &slice, node] {
            try {
                if (!frame.stopped()) slice(node);
            } catch (...) {
                std::lock_guard lock(frame.mutex);
                if (!frame.error) frame.error = std::current_exception();
                frame.stopSource.request_stop();
            }
            std::lock_guard lock(frame.mutex);
            if (--frame.outstanding == 0) frame.changed.notify_all();
        };
        if (workers)
            workers->submit(std::move(run));
        else
            run();
    };
    slice = [&](Node* node) {
        if (needsSplit(node->slab, frame.maxPoints, frame.maxDepth)) {
            const auto ts = Clock::now();
            const auto [back, front] = splitSlab(m_points, node->slab);
            const double sliced = secondsSince(ts);
            Node* b = nullptr;
            Node* f = nullptr;
            {
                std::lock_guard lock(frame.mutex);
                frame.sliceSeconds += sliced;
                b = &frame.nodes.emplace_back();
                b->slab = back;
                f = &frame.nodes.emplace_back();
                f->slab = front;
                node->back = b;
                node->front = f;
                node->state = Node::State::Split;
                if (frame.awaited == node) frame.changed.notify_all();
            }
            // The pool's own-queue order is newest first: queue the front half first so that this worker
            // meshes the back half (delivered earlier) next. Inline, the order of the calls is the order.
            if (workers) {
                spawn(f);
                spawn(b);
            } else {
                spawn(b);
                spawn(f);
            }
            return;
        }
        Record* record = nullptr;
        {
            std::lock_guard lock(frame.mutex);
            record = &newRecord();
        }
        record->slab = node->slab;
        meshSlab(frame, *record);
        std::lock_guard lock(frame.mutex);
        node->record = record;
        node->state = Node::State::Leaf;
        if (frame.awaited == node) frame.changed.notify_all();
    };
    spawn(root);

    // The consumer: an in-order walk of the halving tree, waiting for each node to be decided.
    Deliverer<Record> deliverer(consumer, stats, zLo, zHi);
    std::vector<Node*> stack{root};
    const std::stop_token token = frame.stopSource.get_token();
    try {
        while (!stack.empty() && !frame.stopped()) {
            Node* node = stack.back();
            stack.pop_back();
            {
                std::unique_lock lock(frame.mutex);
                frame.awaited = node;
                const bool decided =
                    frame.changed.wait(lock, token, [&] { return node->state != Node::State::Pending; });
                frame.awaited = nullptr;
                if (!decided) break;
            }
            if (node->state == Node::State::Split) {
                stack.push_back(node->front);
                stack.push_back(node->back);
                continue;
            }
            m_order.push_back(node->record);
            deliverer.add(*node->record);
        }
        if (!frame.stopped()) deliverer.finish();
    } catch (...) {
        // The tasks use this function's locals: let them finish before the exception leaves.
        frame.stopSource.request_stop();
        frame.waitForTasks();
        throw;
    }
    frame.waitForTasks();
    if (frame.error) std::rethrow_exception(frame.error);
}

void FramePipeline::deliverCached(Frame& frame, SlabConsumer& consumer, FrameStats& stats) {
    const std::size_t points = m_points.index.size(); // the coordinates may have been released
    stats.points = points;
    stats.clippedPoints = m_volume->pointCount() - points;
    const bool newField = m_field != m_cachedField;
    const bool culling = m_settings.transferFunctionCulling && m_table;
    const bool recull = newField || culling != m_cachedCulling ||
                        (culling && m_table->opacityKey() != m_cachedOpacityKey);
    if (newField && m_points.value.size() == points) { // keeps viewPoints() consistent
        const std::vector<float>& field = m_volume->fields[m_field].values;
        for (std::size_t i = 0; i < points; ++i)
            m_points.value[i] = pipelineValue(field[m_points.index[i]]);
    }
    if (newField || recull) {
        const auto t0 = Clock::now();
        WorkerPool* workers = frame.serial ? nullptr : m_pool.get();
        const auto work = [this, newField](Record* r) {
            if (newField) readValues(*r);
            cullSlab(*r);
        };
        if (!workers) {
            for (Record* r : m_order)
                work(r);
        } else {
            // Slabs in chunks of about equal triangle counts would balance better; slabs are many and
            // similar, so one task per slab is enough.
            for (Record* r : m_order) {
                {
                    std::lock_guard lock(frame.mutex);
                    ++frame.outstanding;
                }
                workers->submit([&frame, &work, r] {
                    work(r);
                    std::lock_guard lock(frame.mutex);
                    if (--frame.outstanding == 0) frame.changed.notify_all();
                });
            }
            frame.waitForTasks();
        }
        frame.cullSeconds += secondsSince(t0);
    }
    if (m_order.empty()) return;
    Deliverer<Record> deliverer(consumer, stats, m_rootFar, m_rootNear);
    for (const Record* r : m_order) {
        if (frame.stopped()) return;
        deliverer.add(*r);
    }
    deliverer.finish();
}

} // namespace slabcast

namespace slabcast {
namespace {

// The angle of the rotation taking `a` to `b`, degrees.
double rotationDegrees(const glm::dmat3& a, const glm::dmat3& b) {
    const glm::dmat3 r = b * glm::transpose(a);
    const double c = std::clamp(0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0), -1.0, 1.0);
    return std::acos(c) * 180.0 / 3.14159265358979323846;
}

} // namespace

bool FramePipeline::canCohere(const GeometryKey& key, const Camera& camera, double& accumulated,
                              double& step) const {
    if (!m_settings.coherentFrames || !m_anchor.valid || !m_cachedGeometry || m_order.empty()) return false;
    const GeometryKey& c = *m_cachedGeometry;
    if (c.volume != key.volume || c.projection != key.projection || c.boundary != key.boundary ||
        !sameSlicing(c.slicing, key.slicing) || !sameBounds(c.clipBox, key.clipBox))
        return false;
    if (key.projection == Projection::Perspective) {
        // An orbit about the same centre at the same distance: the eye moves with the rotation only.
        const double scale = std::max(1.0, m_volume->bounds().diagonal());
        if (glm::length(camera.centre - m_anchor.centre) > 1e-9 * scale) return false;
        if (std::abs(camera.distance() - m_anchor.distance) > 1e-9 * std::max(1.0, m_anchor.distance))
            return false;
    }
    accumulated = rotationDegrees(m_anchor.rotation, key.rotation);
    step = rotationDegrees(m_lastRotation, key.rotation);
    return accumulated <= m_settings.coherentMaxDegrees + 1e-9;
}

bool FramePipeline::coherentFrame(Frame& frame, SlabConsumer& consumer, FrameStats& stats, bool repair) {
    const auto t0 = Clock::now();
    WorkerPool* workers = frame.serial ? nullptr : m_pool.get();
    transformToViewInOrder(*m_volume, m_volume->fields[m_field], frame.info.camera, m_points, workers);

    double zLo = 0.0, zHi = 0.0;
    std::tie(zLo, zHi) = placeBox(frame);
    // Each kept slab moves with its points' mean depth: its cell, its plane. Then back to front by plane.
    for (Record* r : m_order) {
        if (r->slab.empty()) continue;
        double sum = 0.0;
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (std::size_t i = r->slab.begin; i < r->slab.end; ++i) {
            const float z = m_points.z[i];
            sum += z;
            lo = std::min(lo, z);
            hi = std::max(hi, z);
        }
        const double shift = sum / double(r->slab.size()) - r->anchorMean;
        r->slab.zFar = r->anchorFar + shift;
        r->slab.zNear = r->anchorNear + shift;
        r->planeZ = r->anchorPlane + shift;
        zLo = std::min(zLo, double(lo));
        zHi = std::max(zHi, double(hi));
    }
    if (frame.info.camera.projection == Projection::Perspective) {
        // A kept point in front of the near plane (the eye came close to the data): re-slice.
        const double limit = -frame.info.depth.nearDistance - frame.info.origin.z;
        if (zHi > limit) {
            for (float z : m_points.z)
                if (!(double(z) <= limit)) return false;
        }
        zHi = std::min(zHi, limit);
    }
    // Empty slabs draw nothing; they keep their place behind the next slab with points.
    double lastPlane = -std::numeric_limits<double>::infinity();
    for (Record* r : m_order) {
        if (r->slab.empty()) {
            r->planeZ = r->slab.zFar = r->slab.zNear = lastPlane;
            r->slab.thickness = 0.0;
        } else {
            lastPlane = r->planeZ;
            r->slab.thickness = r->slab.zNear - r->slab.zFar;
        }
    }
    std::stable_sort(m_order.begin(), m_order.end(),
                     [](const Record* a, const Record* b) { return a->planeZ < b->planeZ; });
    m_rootFar = zLo;
    m_rootNear = zHi;
    stats.points = m_points.size();
    stats.clippedPoints = m_volume->pointCount() - m_points.size();
    stats.transformSeconds = secondsSince(t0);

    Deliverer<Record> deliverer(consumer, stats, zLo, zHi);
    if (!workers) {
        for (Record* r : m_order) {
            if (frame.stopped()) return true;
            remeshSlab(frame, *r, repair);
            if (frame.stopped()) return true;
            deliverer.add(*r);
        }
        deliverer.finish();
        return true;
    }

    // One task per slab, back to front; the consumer takes them in order as they are done.
    std::vector<char> done(m_order.size(), 0);
    for (std::size_t k = 0; k < m_order.size(); ++k) {
        {
            std::lock_guard lock(frame.mutex);
            ++frame.outstanding;
        }
        workers->submit([this, &frame, &done, k, repair] {
            try {
                if (!frame.stopped()) remeshSlab(frame, *m_order[k], repair);
            } catch (...) {
                std::lock_guard lock(frame.mutex);
                if (!frame.error) frame.error = std::current_exception();
                frame.stopSource.request_stop();
            }
            std::lock_guard lock(frame.mutex);
            done[k] = 1;
            --frame.outstanding;
            frame.changed.notify_all();
        });
    }
    const std::stop_token token = frame.stopSource.get_token();
    try {
        for (std::size_t k = 0; k < m_order.size() && !frame.stopped(); ++k) {
            {
                std::unique_lock lock(frame.mutex);
                if (!frame.changed.wait(lock, token, [&] { return done[k] != 0; })) break;
            }
            if (frame.stopped()) break;
            deliverer.add(*m_order[k]);
        }
        if (!frame.stopped()) deliverer.finish();
    } catch (...) {
        frame.stopSource.request_stop();
        frame.waitForTasks();
        throw;
    }
    frame.waitForTasks();
    if (frame.error) std::rethrow_exception(frame.error);
    return true;
}

} // namespace slabcast
