// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "pipeline/frame_pipeline.h"
#include "pipeline/slab_mesher.h"
#include "pipeline/transform.h"
#include "pipeline/worker_pool.h"

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <span>
#include <thread>

#include <time.h>

namespace slabcast {
namespace {

// Copies every delivered slab, so that frames can be compared after the spans have gone.
struct RecordedSlab {
    MeshedSlab info;
    std::vector<glm::vec2> positions;
    std::vector<float> values;
    std::vector<std::uint32_t> triangles;
};

class RecordingConsumer : public SlabConsumer {
  public:
    void beginFrame(const FrameInfo& frame) override {
        ++begins;
        info = frame;
        slabs.clear();
    }
    void consumeSlab(const MeshedSlab& s) override {
        RecordedSlab r{s, {s.positions.begin(), s.positions.end()}, {s.values.begin(), s.values.end()},
                       {s.triangles.begin(), s.triangles.end()}};
        r.info.positions = {};
        r.info.values = {};
        r.info.triangles = {};
        r.info.owner.reset(); // a copying consumer: the pipeline may re-use its buffers
        slabs.push_back(std::move(r));
        if (onSlab) onSlab(slabs.size());
    }
    void endFrame(bool complete) override {
        ++ends;
        lastComplete = complete;
    }

    FrameInfo info;
    std::vector<RecordedSlab> slabs;
    int begins = 0, ends = 0;
    bool lastComplete = false;
    std::function<void(std::size_t)> onSlab;
};

std::shared_ptr<const Volume> demo(std::size_t points, std::uint32_t seed = 3) {
    DemoOptions options;
    options.scene = DemoScene::Halos;
    options.points = points;
    options.seed = seed;
    return std::make_shared<const Volume>(generateDemoScene(options));
}

Camera isoCamera(const Volume& v, Projection projection = Projection::Orthographic) {
    return Camera::isometric(v.bounds(), projection);
}

PipelineSettings settings(int threads, std::size_t maxPoints = 500,
                          BoundaryMode boundary = BoundaryMode::Nearest) {
    PipelineSettings s;
    s.threads = threads;
    s.slicing.maxPointsPerSlab = maxPoints;
    s.slicing.targetSlabCount.reset(); // the fixed limit, not the default target
    s.boundary = boundary;
    s.transferFunctionCulling = false;
    s.parallelMinPoints = 0; // parallel whatever the size, so that the tests see the pool at work
    return s;
}

void expectSameFrames(const std::vector<RecordedSlab>& a, const std::vector<RecordedSlab>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].info.order, b[k].info.order);
        EXPECT_EQ(a[k].info.zFar, b[k].info.zFar);
        EXPECT_EQ(a[k].info.thickness, b[k].info.thickness);
        EXPECT_EQ(a[k].positions, b[k].positions) << "slab " << k;
        EXPECT_EQ(a[k].triangles, b[k].triangles) << "slab " << k;
        ASSERT_EQ(a[k].values.size(), b[k].values.size());
        for (std::size_t i = 0; i < a[k].values.size(); ++i)
            EXPECT_TRUE(a[k].values[i] == b[k].values[i] ||
                        (std::isnan(a[k].values[i]) && std::isnan(b[k].values[i])));
    }
}

TEST(WorkerPool, RunsEveryTaskIncludingNestedOnes) {
    WorkerPool pool(3);
    EXPECT_EQ(pool.threadCount(), 3);
    std::atomic<int> done{0};
    for (int i = 0; i < 200; ++i) {
        pool.submit([&] {
            EXPECT_TRUE(pool.isWorkerThread());
            for (int k = 0; k < 5; ++k)
                pool.submit([&] { done.fetch_add(1); });
            done.fetch_add(1);
        });
    }
    while (pool.busy() > 0)
        std::this_thread::yield();
    EXPECT_EQ(done.load(), 200 * 6);
    EXPECT_FALSE(pool.isWorkerThread());
    EXPECT_THROW(WorkerPool(-1), RangeError);
    EXPECT_THROW(WorkerPool(1000), RangeError);
}

TEST(WorkerPool, DestructorRunsQueuedTasks) {
    std::atomic<int> done{0};
    {
        WorkerPool pool(2);
        for (int i = 0; i < 100; ++i)
            pool.submit([&] { done.fetch_add(1); });
    }
    EXPECT_EQ(done.load(), 100);
}

TEST(WorkerPool, ParallelForRunsEveryBodyAndRethrows) {
    WorkerPool pool(2);
    std::vector<int> hits(1000, 0);
    pool.parallelFor(hits.size(), [&](std::size_t i) { hits[i] += 1; });
    EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), 1000);
    EXPECT_THROW(pool.parallelFor(10,
                                  [](std::size_t i) {
                                      if (i == 7) throw RangeError("seven");
                                  }),
                 RangeError);
    pool.waitIdle();
    EXPECT_EQ(pool.busy(), 0u);
}

TEST(Transform, ParallelEqualsSerial) {
    const auto volume = demo(300000);
    const Camera camera = isoCamera(*volume, Projection::Perspective);
    WorkerPool pool(3);
    const Bounds b = volume->bounds();
    for (const std::optional<Bounds>& clip : {std::optional<Bounds>{}, std::optional<Bounds>{Bounds{
                                                  b.min + 0.3 * b.size(), b.max - 0.1 * b.size()}}}) {
        ViewPoints serial, parallel;
        transformToView(*volume, volume->fields[1], camera, serial, clip);
        transformToView(*volume, volume->fields[1], camera, parallel, clip, &pool);
        EXPECT_EQ(serial.x, parallel.x);
        EXPECT_EQ(serial.y, parallel.y);
        EXPECT_EQ(serial.z, parallel.z);
        EXPECT_EQ(serial.index, parallel.index);
        EXPECT_EQ(serial.value, parallel.value);
        EXPECT_EQ(serial.clipped, parallel.clipped);
        EXPECT_EQ(serial.origin, parallel.origin);
        if (clip) {
            EXPECT_GT(serial.clipped, 1000u);
        } else {
            EXPECT_EQ(serial.size(), volume->pointCount());
        }
    }
}

TEST(FramePipeline, SlabsTileThePointsBackToFront) {
    const auto volume = demo(20000);
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        FramePipeline pipeline;
        pipeline.setVolume(volume);
        pipeline.setSettings(settings(2));
        RecordingConsumer consumer;
        const FrameStats stats = pipeline.render(isoCamera(*volume, projection), consumer);
        EXPECT_TRUE(stats.complete);
        EXPECT_TRUE(consumer.lastComplete);
        EXPECT_EQ(consumer.begins, 1);
        EXPECT_EQ(consumer.ends, 1);
        EXPECT_EQ(stats.points, volume->pointCount());
        const std::vector<Slab> slabs = pipeline.slabs();
        EXPECT_EQ(stats.slabs, slabs.size());
        EXPECT_GT(slabs.size(), 20u);
        EXPECT_TRUE(isValid(pipeline.viewPoints(), slabs, pipeline.settings().slicing));
        // Delivered back to front, numbered in order, each on its mid-plane.
        ASSERT_FALSE(consumer.slabs.empty());
        for (std::size_t k = 0; k < consumer.slabs.size(); ++k) {
            const MeshedSlab& s = consumer.slabs[k].info;
            EXPECT_EQ(s.order, k);
            EXPECT_GE(s.planeZ, s.zFar);
            EXPECT_LE(s.planeZ, s.zNear);
            EXPECT_DOUBLE_EQ(s.thickness, s.zNear - s.zFar);
            if (k > 0) {
                EXPECT_EQ(consumer.slabs[k - 1].info.zNear, s.zFar) << "delivered slabs tile the depth";
            }
        }
        // Delivered slabs cover the whole depth, empty slabs' included (nothing is culled here).
        EXPECT_EQ(consumer.slabs.front().info.zFar, slabs.front().zFar);
        EXPECT_EQ(consumer.slabs.back().info.zNear, slabs.back().zNear);
        // The slabs' thicknesses add up to the first slab's: the opacity integral sees the whole depth.
        double total = 0.0;
        for (const Slab& s : slabs)
            total += s.thickness;
        EXPECT_NEAR(total, slabs.back().zNear - slabs.front().zFar, 1e-9 * total);
    }
}

TEST(FramePipeline, SerialEqualsParallel) {
    const auto volume = demo(30000, 5);
    for (BoundaryMode mode : {BoundaryMode::Nearest, BoundaryMode::Transparent, BoundaryMode::Hull}) {
        for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
            std::vector<std::vector<RecordedSlab>> frames;
            for (int threads : {1, 2, 4}) {
                FramePipeline pipeline;
                pipeline.setVolume(volume);
                pipeline.setSettings(settings(threads, 800, mode));
                RecordingConsumer consumer;
                const FrameStats stats = pipeline.render(isoCamera(*volume, projection), consumer);
                EXPECT_EQ(stats.threads, threads);
                frames.push_back(consumer.slabs);
            }
            expectSameFrames(frames[0], frames[1]);
            expectSameFrames(frames[0], frames[2]);
        }
    }
}

TEST(FramePipeline, MeshesAreDelaunayAndCoverTheBox) {
    const auto volume = demo(3000);
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    pipeline.setSettings(settings(2, 200, BoundaryMode::Nearest));
    RecordingConsumer consumer;
    const Camera camera = Camera::axisView(volume->bounds(), ViewAxis::MinusZ, Projection::Orthographic);
    pipeline.render(camera, consumer);
    ASSERT_FALSE(consumer.slabs.empty());
    const glm::dvec3 size = volume->bounds().size();
    for (const RecordedSlab& r : consumer.slabs) {
        SlabMesh mesh;
        mesh.positions = r.positions;
        mesh.values = r.values;
        mesh.triangles = r.triangles;
        EXPECT_TRUE(isDelaunay(mesh));
        // Looking down -z, the polygon is the box's x-y rectangle: the mesh's area is the box's.
        double area = 0.0;
        for (std::size_t t = 0; t < r.triangles.size(); t += 3) {
            const glm::dvec2 a = r.positions[r.triangles[t]], b = r.positions[r.triangles[t + 1]],
                             c = r.positions[r.triangles[t + 2]];
            area += 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
        }
        EXPECT_NEAR(area, size.x * size.y, 1e-4 * size.x * size.y);
    }
}

TEST(FramePipeline, TargetSlabCountFollowsTheLevelSize) {
    for (std::size_t n : {2000u, 40000u}) {
        const auto volume = demo(n);
        FramePipeline pipeline;
        pipeline.setVolume(volume);
        PipelineSettings s = settings(2);
        s.slicing.targetSlabCount = 50;
        pipeline.setSettings(s);
        RecordingConsumer consumer;
        const FrameStats stats = pipeline.render(isoCamera(*volume), consumer);
        EXPECT_GE(stats.slabs, 50u) << n;
        EXPECT_LE(stats.slabs, 400u) << n;
    }
}

TEST(FramePipeline, ReusesMeshesWhenOnlyTheTransferFunctionOrAnOrthographicPanChanges) {
    const auto volume = demo(20000);
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    pipeline.setSettings(settings(2));
    RecordingConsumer first, second;
    Camera camera = isoCamera(*volume);
    const FrameStats a = pipeline.render(camera, first);
    EXPECT_FALSE(a.reusedMeshes);
    const FrameStats b = pipeline.render(camera, second);
    EXPECT_TRUE(b.reusedMeshes);
    EXPECT_EQ(b.meshSeconds, 0.0);
    expectSameFrames(first.slabs, second.slabs);

    // Pan and zoom an orthographic camera: same meshes, new origin.
    const glm::dvec3 right = glm::normalize(glm::cross(camera.viewDirection(), camera.up));
    Camera panned = camera;
    panned.eye += 0.3 * right;
    panned.centre += 0.3 * right;
    panned.parallelScale *= 0.5;
    RecordingConsumer third, fresh;
    EXPECT_TRUE(pipeline.render(panned, third).reusedMeshes);
    EXPECT_NE(third.info.origin, first.info.origin);
    FramePipeline other;
    other.setVolume(volume);
    other.setSettings(settings(2));
    other.render(panned, fresh);
    ASSERT_EQ(third.slabs.size(), fresh.slabs.size());
    for (std::size_t k = 0; k < fresh.slabs.size(); ++k) {
        EXPECT_EQ(third.slabs[k].triangles, fresh.slabs[k].triangles);
        for (std::size_t i = 0; i < fresh.slabs[k].positions.size(); ++i)
            EXPECT_NEAR(glm::distance(third.slabs[k].positions[i], fresh.slabs[k].positions[i]), 0.0f, 1e-5f);
    }

    // A rotation, a perspective eye move, a clip box or new slicing re-mesh.
    Camera rotated = camera;
    rotated.eye += 0.2 * camera.up;
    RecordingConsumer c;
    EXPECT_FALSE(pipeline.render(rotated, c).reusedMeshes);
    PipelineSettings s = pipeline.settings();
    s.slicing.maxPointsPerSlab = 700;
    pipeline.setSettings(s);
    EXPECT_FALSE(pipeline.render(rotated, c).reusedMeshes);
    EXPECT_TRUE(pipeline.render(rotated, c).reusedMeshes);
    Camera persp = isoCamera(*volume, Projection::Perspective);
    EXPECT_FALSE(pipeline.render(persp, c).reusedMeshes);
    persp.viewAngle = 20.0; // a zoom by view angle keeps the eye
    EXPECT_TRUE(pipeline.render(persp, c).reusedMeshes);
    persp.eye += 0.1 * (persp.centre - persp.eye);
    EXPECT_FALSE(pipeline.render(persp, c).reusedMeshes);
}

TEST(FramePipeline, NewFieldReadsValuesIntoTheKeptMeshes) {
    const auto volume = demo(15000);
    ASSERT_GE(volume->fields.size(), 2u);
    for (BoundaryMode mode : {BoundaryMode::Nearest, BoundaryMode::Transparent}) {
        FramePipeline pipeline;
        pipeline.setVolume(volume, 0);
        pipeline.setSettings(settings(2, 500, mode));
        RecordingConsumer a, b;
        const Camera camera = isoCamera(*volume);
        pipeline.render(camera, a);
        pipeline.setField(1);
        EXPECT_TRUE(pipeline.render(camera, b).reusedMeshes);
        FramePipeline fresh;
        fresh.setVolume(volume, 1);
        fresh.setSettings(settings(2, 500, mode));
        RecordingConsumer c;
        fresh.render(camera, c);
        expectSameFrames(b.slabs, c.slabs);
    }
}

TransferFunction bandTf(const Volume& v) {
    const FieldStats& st = v.fields[0].stats;
    TransferFunction tf;
    tf.colors = {{0.0, {0, 0, 1}}, {1.0, {1, 1, 0}}};
    tf.opacities = {{0.0, 0.0}, {0.55, 0.0}, {0.6, 1.0}, {0.65, 0.0}, {1.0, 0.0}};
    tf.rangeMin = st.min;
    tf.rangeMax = st.max;
    return tf;
}

TEST(FramePipeline, CullingDropsOnlyInvisibleTriangles) {
    const auto volume = demo(20000);
    const auto table = std::make_shared<const TransferTable>(bandTf(*volume));
    for (BoundaryMode mode : {BoundaryMode::Nearest, BoundaryMode::Transparent, BoundaryMode::Hull}) {
        FramePipeline plain, culled;
        plain.setVolume(volume);
        culled.setVolume(volume);
        plain.setSettings(settings(2, 500, mode));
        PipelineSettings s = settings(2, 500, mode);
        s.transferFunctionCulling = true;
        culled.setSettings(s);
        culled.setTransferTable(table);
        RecordingConsumer all, visible;
        const Camera camera = isoCamera(*volume);
        const FrameStats full = plain.render(camera, all);
        const FrameStats cut = culled.render(camera, visible);
        EXPECT_GT(cut.culledTriangles, full.triangles / 4) << "the band should hide most triangles";
        EXPECT_EQ(cut.triangles + cut.culledTriangles, full.triangles);
        // Match slabs by depth; every dropped triangle draws nothing anywhere.
        std::size_t k = 0;
        for (const RecordedSlab& f : all.slabs) {
            const RecordedSlab* v = nullptr;
            while (k < visible.slabs.size() && visible.slabs[k].info.zFar < f.info.zFar)
                ++k;
            if (k < visible.slabs.size() && visible.slabs[k].info.zFar == f.info.zFar) v = &visible.slabs[k];
            std::set<std::array<std::uint32_t, 3>> kept;
            if (v) {
                EXPECT_EQ(v->positions, f.positions);
                for (std::size_t t = 0; t < v->triangles.size(); t += 3)
                    kept.insert({v->triangles[t], v->triangles[t + 1], v->triangles[t + 2]});
            }
            for (std::size_t t = 0; t < f.triangles.size(); t += 3) {
                if (kept.count({f.triangles[t], f.triangles[t + 1], f.triangles[t + 2]})) continue;
                const float a = f.values[f.triangles[t]], b = f.values[f.triangles[t + 1]],
                            c = f.values[f.triangles[t + 2]];
                for (int i = 0; i <= 20; ++i)
                    for (int j = 0; i + j <= 20; ++j) {
                        const double wa = i / 20.0, wb = j / 20.0, wc = 1.0 - wa - wb;
                        const double value = (std::isnan(a) ? 0 : wa * a) + (std::isnan(b) ? 0 : wb * b) +
                                             (std::isnan(c) ? 0 : wc * c);
                        const double weight =
                            (std::isnan(a) ? 0 : wa) + (std::isnan(b) ? 0 : wb) + (std::isnan(c) ? 0 : wc);
                        if (weight > 0) {
                            ASSERT_EQ(table->lookup(value / weight).w, 0.0f);
                        }
                    }
            }
        }
    }
}

TEST(FramePipeline, OpacityEditRecullsWithoutRemeshing) {
    const auto volume = demo(10000);
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    PipelineSettings s = settings(2);
    s.transferFunctionCulling = true;
    pipeline.setSettings(s);
    TransferFunction tf = bandTf(*volume);
    pipeline.setTransferTable(std::make_shared<const TransferTable>(tf));
    RecordingConsumer c;
    const Camera camera = isoCamera(*volume);
    const FrameStats a = pipeline.render(camera, c);
    tf.opacities = {{0.0, 1.0}, {1.0, 1.0}};
    pipeline.setTransferTable(std::make_shared<const TransferTable>(tf));
    const FrameStats b = pipeline.render(camera, c);
    EXPECT_TRUE(b.reusedMeshes);
    EXPECT_EQ(b.culledTriangles, 0u);
    EXPECT_EQ(b.triangles, a.triangles + a.culledTriangles);
    tf.opacities = {{0.0, 0.0}, {1.0, 0.0}};
    pipeline.setTransferTable(std::make_shared<const TransferTable>(tf));
    const FrameStats d = pipeline.render(camera, c);
    EXPECT_EQ(d.deliveredSlabs, 0u);
    EXPECT_EQ(c.slabs.size(), 0u);
}

TEST(FramePipeline, ClipBoxDropsPointsAndBoundsTheSlabs) {
    const auto volume = demo(20000);
    const Bounds b = volume->bounds();
    Bounds clip;
    clip.min = b.min + 0.25 * b.size();
    clip.max = b.max - 0.25 * b.size();
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    PipelineSettings s = settings(2, 300, BoundaryMode::Nearest);
    s.clipBox = clip;
    pipeline.setSettings(s);
    RecordingConsumer consumer;
    const Camera camera = Camera::axisView(b, ViewAxis::MinusZ, Projection::Orthographic);
    const FrameStats stats = pipeline.render(camera, consumer);
    std::size_t inside = 0;
    for (std::size_t i = 0; i < volume->pointCount(); ++i) {
        const glm::dvec3 p = volume->absolutePosition(i);
        inside += p.x >= clip.min.x && p.x <= clip.max.x && p.y >= clip.min.y && p.y <= clip.max.y &&
                  p.z >= clip.min.z && p.z <= clip.max.z;
    }
    EXPECT_EQ(stats.points, inside);
    EXPECT_EQ(stats.clippedPoints, volume->pointCount() - inside);
    // Every slab lies within the clip box's depth, every vertex within its x-y rectangle.
    const double depth = clip.size().z;
    const std::vector<Slab> slabs = pipeline.slabs();
    EXPECT_NEAR(slabs.back().zNear - slabs.front().zFar, depth, 1e-6 * depth);
    const glm::dvec3 lo = glm::dvec3(camera.viewMatrix() * glm::dvec4(clip.min, 1.0)) - consumer.info.origin;
    const glm::dvec3 hi = glm::dvec3(camera.viewMatrix() * glm::dvec4(clip.max, 1.0)) - consumer.info.origin;
    for (const RecordedSlab& r : consumer.slabs)
        for (const glm::vec2& p : r.positions) {
            EXPECT_GE(p.x, std::min(lo.x, hi.x) - 1e-5);
            EXPECT_LE(p.x, std::max(lo.x, hi.x) + 1e-5);
            EXPECT_GE(p.y, std::min(lo.y, hi.y) - 1e-5);
            EXPECT_LE(p.y, std::max(lo.y, hi.y) + 1e-5);
        }
    // A clip box outside the data: nothing.
    s.clipBox = Bounds{b.max + 1.0, b.max + 2.0};
    pipeline.setSettings(s);
    EXPECT_EQ(pipeline.render(camera, consumer).points, 0u);
    EXPECT_TRUE(consumer.slabs.empty());
    s.clipBox = Bounds{b.max, b.min};
    EXPECT_THROW(pipeline.setSettings(s), RangeError);
}

TEST(FramePipeline, StopFromTheConsumerCancelsAndLeavesNoWork) {
    const auto volume = demo(60000);
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    pipeline.setSettings(settings(2, 300));
    std::stop_source stop;
    RecordingConsumer consumer;
    consumer.onSlab = [&](std::size_t n) {
        if (n == 3) stop.request_stop();
    };
    const FrameStats stats = pipeline.render(isoCamera(*volume), consumer, stop.get_token());
    EXPECT_FALSE(stats.complete);
    EXPECT_FALSE(consumer.lastComplete);
    EXPECT_EQ(consumer.ends, 1);
    EXPECT_EQ(consumer.slabs.size(), 3u);
    EXPECT_EQ(pipeline.busyTasks(), 0u);
    EXPECT_TRUE(pipeline.slabs().empty());
    // The next frame starts afresh and completes.
    consumer.onSlab = nullptr;
    const FrameStats next = pipeline.render(isoCamera(*volume), consumer);
    EXPECT_TRUE(next.complete);
    EXPECT_FALSE(next.reusedMeshes);
}

/// CPU time used so far by every thread of the process, or by the calling thread, in seconds.
double cpuSeconds(clockid_t clock) {
    timespec t{};
    clock_gettime(clock, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// A stop requested by another thread while the frame's one big slab is being meshed ends the frame inside the
// mesher: the mesh is not finished (FrameStats::meshSeconds counts finished meshes only), nothing is delivered
// and no task is left. The moment of the stop is set in CPU time, which a busy machine or a sanitizer does not
// shift against the work: the canceller waits until the process has done a quarter of the CPU work of an
// uncancelled frame, of which transforming the points is about 1% and meshing nearly all the rest (a frame's
// CPU time varies by up to twice with its page faults, hence a quarter, not a half). Should the canceller be
// kept off the CPU so long that the mesh is done before its stop, the attempt is repeated with the stop at an
// eighth, then a sixteenth; a mesher that ignores the stop fails every attempt.
TEST(FramePipeline, StopFromAnotherThreadInterruptsOneBigSlab) {
    const auto volume = demo(200000);
    for (int threads : {1, 2}) {
        FramePipeline pipeline;
        pipeline.setVolume(volume);
        pipeline.setSettings(settings(threads, 10'000'000)); // one slab of every point
        RecordingConsumer consumer;
        // The CPU work of an uncancelled frame that meshes: the second, as every attempt is (the first
        // allocates what the others re-use and takes nearly twice as long).
        ASSERT_TRUE(pipeline.render(isoCamera(*volume), consumer).complete);
        pipeline.invalidate();
        const double c0 = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
        const FrameStats full = pipeline.render(isoCamera(*volume), consumer);
        const double work = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID) - c0;
        ASSERT_TRUE(full.complete);
        ASSERT_EQ(full.slabs, 1u);
        ASSERT_GT(full.meshSeconds, 0.0);
        bool interrupted = false;
        for (int attempt = 0; attempt < 3 && !interrupted; ++attempt) {
            const double at = work / double(4 << attempt);
            pipeline.invalidate(); // mesh again
            std::stop_source stop;
            std::atomic<bool> rendered{false};
            const double start = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
            std::thread canceller([&] {
                // The process's CPU time less the canceller's own.
                while (!rendered.load() &&
                       cpuSeconds(CLOCK_PROCESS_CPUTIME_ID) - cpuSeconds(CLOCK_THREAD_CPUTIME_ID) - start < at)
                    std::this_thread::sleep_for(std::chrono::microseconds(200));
                stop.request_stop();
            });
            const FrameStats stats = pipeline.render(isoCamera(*volume), consumer, stop.get_token());
            rendered.store(true);
            canceller.join();
            EXPECT_EQ(pipeline.busyTasks(), 0u);
            EXPECT_EQ(consumer.ends, consumer.begins);
            if (stats.meshSeconds > 0.0) {
                std::printf("  %d thread(s), attempt %d: the mesh was done before the stop came\n", threads, attempt);
                continue;
            }
            interrupted = true;
            EXPECT_FALSE(stats.complete);
            EXPECT_TRUE(consumer.slabs.empty());
        }
        EXPECT_TRUE(interrupted) << threads << " thread(s): the stop never ended the meshing of the slab";
        EXPECT_TRUE(pipeline.render(isoCamera(*volume), consumer).complete);
        EXPECT_EQ(consumer.slabs.size(), 1u);
    }
}

TEST(FramePipeline, ConsumerExceptionPropagatesAfterTheTasksStop) {
    const auto volume = demo(30000);
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    pipeline.setSettings(settings(2, 300));
    RecordingConsumer consumer;
    consumer.onSlab = [](std::size_t n) {
        if (n == 2) throw IoError("frame.exr", "disk full");
    };
    EXPECT_THROW(pipeline.render(isoCamera(*volume), consumer), IoError);
    EXPECT_EQ(pipeline.busyTasks(), 0u);
    consumer.onSlab = nullptr;
    EXPECT_TRUE(pipeline.render(isoCamera(*volume), consumer).complete);
}

TEST(FramePipeline, PerspectiveEyeInsideTheDataDropsWhatIsBehindIt) {
    const auto volume = demo(20000);
    Camera camera = isoCamera(*volume, Projection::Perspective);
    camera.eye = volume->bounds().centre() + 0.1 * volume->bounds().size();
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    pipeline.setSettings(settings(2));
    RecordingConsumer consumer;
    const FrameStats stats = pipeline.render(camera, consumer);
    EXPECT_TRUE(stats.complete);
    EXPECT_GT(stats.clippedPoints, 1000u);
    EXPECT_LT(stats.clippedPoints, volume->pointCount());
    EXPECT_TRUE(isValid(pipeline.viewPoints(), pipeline.slabs()));
    for (const RecordedSlab& r : consumer.slabs) {
        EXPECT_LT(consumer.info.origin.z + r.info.zNear, 0.0);
        for (const glm::vec2& p : r.positions)
            EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y));
    }
}

TEST(FramePipeline, DegenerateVolumesGiveValidFrames) {
    const auto make = [](std::vector<glm::dvec3> points) {
        auto v = std::make_shared<Volume>();
        v->setPositions(points);
        v->addField("f", std::vector<float>(points.size(), 1.0f));
        v->finalize();
        return std::shared_ptr<const Volume>(v);
    };
    const std::vector<std::shared_ptr<const Volume>> volumes = {
        make({{1, 2, 3}}),
        make({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}),        // collinear
        make(std::vector<glm::dvec3>(100, glm::dvec3(5, 5, 5))), // all duplicates
        make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}),        // flat
    };
    for (const auto& volume : volumes) {
        for (BoundaryMode mode : {BoundaryMode::Nearest, BoundaryMode::Hull}) {
            for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
                FramePipeline pipeline;
                pipeline.setVolume(volume);
                pipeline.setSettings(settings(2, 16, mode));
                RecordingConsumer consumer;
                const FrameStats stats = pipeline.render(isoCamera(*volume, projection), consumer);
                EXPECT_TRUE(stats.complete);
                for (const RecordedSlab& r : consumer.slabs)
                    for (std::uint32_t i : r.triangles)
                        EXPECT_LT(i, r.positions.size());
            }
        }
    }
}

TEST(FramePipeline, SmallFramesRunSerially) {
    const auto volume = demo(5000);
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    PipelineSettings s = settings(2);
    s.parallelMinPoints = 10000;
    pipeline.setSettings(s);
    RecordingConsumer consumer;
    EXPECT_EQ(pipeline.render(isoCamera(*volume), consumer).threads, 1);
    s.parallelMinPoints = 5000;
    pipeline.setSettings(s);
    EXPECT_EQ(pipeline.render(isoCamera(*volume), consumer).threads, 2);
}

TEST(FramePipeline, RejectsBadSetup) {
    FramePipeline pipeline;
    RecordingConsumer consumer;
    EXPECT_THROW(pipeline.render(Camera{}, consumer), Error);
    EXPECT_THROW(pipeline.setVolume(nullptr), RangeError);
    const auto volume = demo(100);
    EXPECT_THROW(pipeline.setVolume(volume, 99), RangeError);
    pipeline.setVolume(volume);
    EXPECT_THROW(pipeline.setField(99), RangeError);
    PipelineSettings s;
    s.threads = -1;
    EXPECT_THROW(pipeline.setSettings(s), RangeError);
    s.threads = 0;
    s.slicing.maxPointsPerSlab = 0;
    EXPECT_THROW(pipeline.setSettings(s), RangeError);
    Camera bad;
    bad.eye = bad.centre;
    EXPECT_THROW(pipeline.render(bad, consumer), RangeError);
    EXPECT_EQ(consumer.begins, 0);
}

// Regression (issue 10, soak): the slab records kept their vectors' capacity for re-use, so after one frame
// of the finest level every later frame of a coarse level held the finest frame's meshes, and over thousands
// of frames every record crept up to the largest slab it was ever handed (the soak's heap grew by 60 MiB in
// 2,000 frames). The storage now follows the level drawn, and the meshes stay the same.
TEST(FramePipeline, Issue10SoakMeshStorageFollowsTheLevelDrawn) {
    const auto fine = demo(400000);
    const auto coarse = demo(5000, 4);
    PipelineSettings s; // the workbench's slicing: 25 slabs whatever the level's size
    s.threads = 2;
    FramePipeline pipeline, coarseOnly;
    pipeline.setSettings(s);
    coarseOnly.setSettings(s);
    coarseOnly.setVolume(coarse);
    RecordingConsumer consumer, reference;
    std::size_t firstCoarse = 0;
    for (int k = 0; k < 3; ++k) {
        Camera camera = isoCamera(*fine, Projection::Perspective);
        camera.eye += glm::dvec3(0.05 * k, -0.03 * k, 0.0) * fine->bounds().diagonal(); // a new view each time
        pipeline.setVolume(fine);
        ASSERT_TRUE(pipeline.render(camera, consumer).complete);
        const std::size_t fineBytes = pipeline.retainedMeshBytes();
        pipeline.setVolume(coarse);
        ASSERT_TRUE(pipeline.render(camera, consumer).complete);
        const std::size_t coarseBytes = pipeline.retainedMeshBytes();
        EXPECT_LT(coarseBytes, fineBytes / 4) << "cycle " << k;
        if (k == 0) firstCoarse = coarseBytes;
        EXPECT_LE(coarseBytes, 2 * firstCoarse) << "no creep, cycle " << k;
        // The kept storage changes nothing: the same frame as a pipeline that never drew the fine level.
        coarseOnly.render(camera, reference);
        expectSameFrames(consumer.slabs, reference.slabs);
    }
}

/// Keeps the frame as the viewport does: the MeshedSlabs with their owners, no copy.
class HoldingConsumer : public SlabConsumer {
  public:
    void beginFrame(const FrameInfo&) override { slabs.clear(); }
    void consumeSlab(const MeshedSlab& s) override { slabs.push_back(s); }
    void endFrame(bool) override {}
    std::vector<MeshedSlab> slabs;
};

std::vector<RecordedSlab> copyOf(const std::vector<MeshedSlab>& held) {
    std::vector<RecordedSlab> out;
    for (const MeshedSlab& s : held) {
        RecordedSlab r{s, {s.positions.begin(), s.positions.end()}, {s.values.begin(), s.values.end()},
                       {s.triangles.begin(), s.triangles.end()}};
        r.info.owner.reset();
        out.push_back(std::move(r));
    }
    return out;
}

using TriangleSet = std::set<std::array<std::uint32_t, 3>>;
TriangleSet triangleSet(std::span<const std::uint32_t> t) {
    TriangleSet out;
    for (std::size_t i = 0; i < t.size(); i += 3) out.insert({t[i], t[i + 1], t[i + 2]});
    return out;
}

/// Issue 9, memory: a consumer that keeps a frame shares the pipeline's buffers (one copy of the meshes), and
/// what it keeps never changes under it, whatever the pipeline does next (copy on write).
TEST(FramePipeline, Issue9HeldFramesShareTheMeshesAndNeverChange) {
    const auto volume = demo(20000);
    FramePipeline pipeline;
    pipeline.setVolume(volume, 0);
    PipelineSettings s = settings(2);
    s.transferFunctionCulling = true;
    pipeline.setSettings(s);
    TransferFunction tf = bandTf(*volume);
    tf.opacities = {{0.0, 0.0}, {0.02, 0.0}, {0.05, 1.0}, {1.0, 1.0}}; // culls the background only
    pipeline.setTransferTable(std::make_shared<const TransferTable>(tf));
    const Camera camera = isoCamera(*volume);
    HoldingConsumer held;
    const FrameStats first = pipeline.render(camera, held);
    ASSERT_TRUE(first.complete);
    ASSERT_GT(held.slabs.size(), 5u);
    ASSERT_GT(first.culledTriangles, 0u);
    for (const MeshedSlab& m : held.slabs) ASSERT_TRUE(m.owner);
    const std::vector<RecordedSlab> original = copyOf(held.slabs);

    // A colour-only edit re-delivers the very buffers the holder has: no copy.
    HoldingConsumer again;
    ASSERT_TRUE(pipeline.render(camera, again).reusedMeshes);
    ASSERT_EQ(again.slabs.size(), held.slabs.size());
    for (std::size_t k = 0; k < held.slabs.size(); ++k) {
        EXPECT_EQ(again.slabs[k].positions.data(), held.slabs[k].positions.data());
        EXPECT_EQ(again.slabs[k].triangles.data(), held.slabs[k].triangles.data());
    }
    again.slabs.clear();

    // An opacity edit re-culls into fresh buffers: the held frame is untouched, the new one is right.
    tf.opacities = {{0.0, 0.0}, {0.1, 0.0}, {0.2, 1.0}, {1.0, 1.0}};
    const auto wide = std::make_shared<const TransferTable>(tf);
    pipeline.setTransferTable(wide);
    RecordingConsumer recull, fresh;
    const FrameStats reculled = pipeline.render(camera, recull);
    ASSERT_TRUE(reculled.reusedMeshes);
    EXPECT_NE(reculled.culledTriangles, first.culledTriangles);
    expectSameFrames(copyOf(held.slabs), original);
    FramePipeline reference;
    reference.setVolume(volume, 0);
    reference.setSettings(s);
    reference.setTransferTable(wide);
    reference.render(camera, fresh);
    ASSERT_EQ(recull.slabs.size(), fresh.slabs.size());
    for (std::size_t k = 0; k < fresh.slabs.size(); ++k) {
        EXPECT_EQ(recull.slabs[k].positions, fresh.slabs[k].positions);
        EXPECT_EQ(triangleSet(recull.slabs[k].triangles), triangleSet(fresh.slabs[k].triangles)) << "slab " << k;
    }

    // A new field and a new view, while still held: untouched.
    pipeline.setField(1);
    RecordingConsumer other;
    ASSERT_TRUE(pipeline.render(camera, other).reusedMeshes);
    Camera turned = camera;
    turned.eye += 0.3 * camera.up;
    ASSERT_FALSE(pipeline.render(turned, other).reusedMeshes);
    expectSameFrames(copyOf(held.slabs), original);

    // Released on another thread while the pipeline meshes (TSan checks the hand-back), the storage is
    // re-used again: the retained bytes stay those of one frame.
    Camera back = camera;
    std::size_t bytes = 0;
    for (int k = 0; k < 4; ++k) {
        back.eye += 0.05 * camera.up;
        std::thread release([slabs = std::move(held.slabs)]() mutable { slabs.clear(); });
        held.slabs.clear();
        ASSERT_TRUE(pipeline.render(back, held).complete);
        release.join();
        if (k == 1) bytes = pipeline.retainedMeshBytes();
        if (k > 1) {
            EXPECT_LE(pipeline.retainedMeshBytes(), bytes * 11 / 10) << "frame " << k;
        }
    }
}

/// releaseWorkingMemory() frees the points' view-space coordinates; re-use, a new field and a new view still
/// give the frames of a pipeline that never released anything.
TEST(FramePipeline, Issue9ReleasedWorkingMemoryChangesNoFrame) {
    const auto volume = demo(20000);
    const PipelineSettings s = settings(2);
    FramePipeline pipeline, reference;
    for (FramePipeline* p : {&pipeline, &reference}) {
        p->setVolume(volume, 0);
        p->setSettings(s);
    }
    const Camera camera = isoCamera(*volume);
    RecordingConsumer a, b;
    pipeline.render(camera, a);
    pipeline.releaseWorkingMemory();
    EXPECT_TRUE(pipeline.viewPoints().x.empty());
    EXPECT_EQ(pipeline.viewPoints().index.size(), volume->pointCount());
    reference.render(camera, b);
    RecordingConsumer c;
    const FrameStats reused = pipeline.render(camera, c);
    EXPECT_TRUE(reused.reusedMeshes);
    EXPECT_EQ(reused.points, volume->pointCount());
    expectSameFrames(c.slabs, b.slabs);
    pipeline.setField(1);
    reference.setField(1);
    pipeline.releaseWorkingMemory();
    RecordingConsumer d, e;
    EXPECT_TRUE(pipeline.render(camera, d).reusedMeshes);
    reference.render(camera, e);
    expectSameFrames(d.slabs, e.slabs);
    Camera turned = camera;
    turned.eye += 0.3 * camera.up;
    RecordingConsumer f, g;
    EXPECT_FALSE(pipeline.render(turned, f).reusedMeshes);
    reference.render(turned, g);
    expectSameFrames(f.slabs, g.slabs);
}

// ---- Issue 9, temporal coherence -----------------------------------------------------------------------

/// `camera` orbited about its centre by `degrees` around its up vector (a drag to the side).
Camera orbited(const Camera& camera, double degrees) {
    const glm::dmat3 r = glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::normalize(camera.up)));
    Camera c = camera;
    c.eye = camera.centre + r * (camera.eye - camera.centre);
    c.up = r * camera.up;
    return c;
}

PipelineSettings coherentSettings(int threads, BoundaryMode boundary = BoundaryMode::Hull) {
    PipelineSettings s = settings(threads, 1500, boundary);
    s.coherentFrames = true;
    s.coherentMaxDegrees = 10.0;
    return s;
}

TriangleSet canonical(std::span<const std::uint32_t> t) {
    TriangleSet out;
    for (std::size_t i = 0; i < t.size(); i += 3) {
        std::array<std::uint32_t, 3> a{t[i], t[i + 1], t[i + 2]};
        std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end()); // same orientation
        out.insert(a);
    }
    return out;
}

// Every delivered slab of the last frame: its points are those of a kept slab, re-transformed for `camera`
// exactly as transformToView does, projected to the slab's plane, and its mesh is their Delaunay
// triangulation, triangle for triangle what triangulateSlab makes of the same points. The delivered depth
// ranges tile the frame's depth back to front.
void expectExactCoherentFrame(const FramePipeline& pipeline, const Volume& volume, const Camera& camera,
                              const std::vector<RecordedSlab>& delivered, BoundaryMode mode) {
    ViewPoints fresh;
    transformToView(volume, volume.fields[0], camera, fresh);
    std::vector<std::size_t> at(volume.pointCount(), SIZE_MAX);
    for (std::size_t i = 0; i < fresh.size(); ++i) at[fresh.index[i]] = i;
    const ViewPoints& p = pipeline.viewPoints();
    ASSERT_EQ(p.size(), fresh.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const std::size_t j = at[p.index[i]];
        ASSERT_NE(j, SIZE_MAX);
        ASSERT_EQ(p.x[i], fresh.x[j]);
        ASSERT_EQ(p.y[i], fresh.y[j]);
        ASSERT_EQ(p.z[i], fresh.z[j]);
        ASSERT_EQ(p.value[i], fresh.value[j]);
    }
    std::vector<Slab> kept;
    for (const Slab& s : pipeline.slabs())
        if (!s.empty()) kept.push_back(s);
    ASSERT_EQ(kept.size(), delivered.size()); // no culling here, and every halos slab has triangles
    for (std::size_t k = 0; k < delivered.size(); ++k) {
        const RecordedSlab& d = delivered[k];
        const Slab& s = kept[k];
        ASSERT_GE(d.positions.size(), s.size());
        std::vector<glm::vec2> projected(s.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
            if (camera.projection == Projection::Orthographic) {
                projected[i] = {p.x[s.begin + i], p.y[s.begin + i]};
            } else {
                const glm::dvec3 o = p.origin;
                const double f = (o.z + d.info.planeZ) / (o.z + double(p.z[s.begin + i]));
                projected[i] = {float((o.x + double(p.x[s.begin + i])) * f - o.x),
                                float((o.y + double(p.y[s.begin + i])) * f - o.y)};
            }
            ASSERT_EQ(d.positions[i], projected[i]) << "slab " << k << " point " << i;
        }
        SlabMesh got;
        got.positions = d.positions;
        got.values = d.values;
        got.triangles = d.triangles;
        got.dataVertexCount = s.size();
        EXPECT_TRUE(got.isValid());
        EXPECT_TRUE(isDelaunay(got)) << "slab " << k;
        std::vector<glm::vec2> polygon(d.positions.begin() + std::ptrdiff_t(s.size()), d.positions.end());
        const SlabMesh expected = triangulateSlab(projected, std::span(p.value).subspan(s.begin, s.size()), polygon, mode);
        EXPECT_EQ(canonical(d.triangles), canonical(expected.triangles)) << "slab " << k;
        EXPECT_EQ(d.info.order, k);
        if (k > 0) {
            EXPECT_EQ(d.info.zFar, delivered[k - 1].info.zNear);
            EXPECT_GE(d.info.planeZ, delivered[k - 1].info.planeZ);
        }
        EXPECT_GE(d.info.thickness, 0.0);
        EXPECT_DOUBLE_EQ(d.info.thickness, d.info.zNear - d.info.zFar);
    }
}

/// A frame after a small rotation keeps the slabs and re-meshes them (repair for hull, ordered insertion
/// otherwise), with exactly the meshes a fresh triangulation of the same points gives.
TEST(FramePipeline, Issue9CoherentFramesAreTheDelaunayMeshesOfTheKeptSlabs) {
    const auto volume = demo(30000);
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        for (BoundaryMode mode : {BoundaryMode::Hull, BoundaryMode::Nearest, BoundaryMode::Transparent}) {
            SCOPED_TRACE(int(mode));
            FramePipeline pipeline;
            pipeline.setVolume(volume, 0);
            pipeline.setSettings(coherentSettings(2, mode));
            Camera camera = isoCamera(*volume, projection);
            RecordingConsumer first;
            const FrameStats anchor = pipeline.render(camera, first);
            ASSERT_TRUE(anchor.complete);
            EXPECT_FALSE(anchor.coherent);
            EXPECT_TRUE(isValid(pipeline.viewPoints(), pipeline.slabs(), pipeline.settings().slicing));
            const std::vector<Slab> anchored = pipeline.slabs();
            for (int frame = 1; frame <= 4; ++frame) {
                camera = orbited(camera, frame == 4 ? 2.0 : 0.5);
                RecordingConsumer c;
                const FrameStats st = pipeline.render(camera, c);
                ASSERT_TRUE(st.complete);
                EXPECT_TRUE(st.coherent) << frame;
                EXPECT_FALSE(st.reusedMeshes);
                EXPECT_NEAR(st.coherentDegrees, frame == 4 ? 3.5 : 0.5 * frame, 1e-6);
                std::size_t nonEmpty = 0;
                for (const Slab& s : anchored) nonEmpty += !s.empty();
                EXPECT_EQ(st.repairedSlabs + st.fallbackSlabs + st.orderedSlabs, nonEmpty);
                if (mode == BoundaryMode::Hull && frame < 4) { EXPECT_GT(st.repairedSlabs, 0u); }
                if (mode != BoundaryMode::Hull || frame == 4) {
                    EXPECT_EQ(st.orderedSlabs, nonEmpty); // a 2-degree step inserts in order
                }
                // The slab assignment is the anchor's: the same point sets.
                std::vector<Slab> now = pipeline.slabs();
                ASSERT_EQ(now.size(), anchored.size());
                std::multiset<std::pair<std::size_t, std::size_t>> a, b;
                for (std::size_t k = 0; k < now.size(); ++k) {
                    a.insert({anchored[k].begin, anchored[k].end});
                    b.insert({now[k].begin, now[k].end});
                }
                EXPECT_EQ(a, b);
                expectExactCoherentFrame(pipeline, *volume, camera, c.slabs, mode);
            }
        }
    }
}

/// Past the accumulated-rotation bound the frame re-slices, and coherence starts again from there.
TEST(FramePipeline, Issue9RotationBeyondTheBoundReslices) {
    const auto volume = demo(20000);
    FramePipeline pipeline;
    pipeline.setVolume(volume, 0);
    PipelineSettings s = coherentSettings(2);
    s.coherentMaxDegrees = 3.5;
    pipeline.setSettings(s);
    Camera camera = isoCamera(*volume);
    RecordingConsumer c;
    EXPECT_FALSE(pipeline.render(camera, c).coherent);
    const std::vector<bool> expected{true, true, true, false, true, true, true, false};
    for (std::size_t frame = 0; frame < expected.size(); ++frame) {
        camera = orbited(camera, 1.0);
        const FrameStats st = pipeline.render(camera, c);
        ASSERT_TRUE(st.complete);
        EXPECT_EQ(st.coherent, expected[frame]) << frame;
        if (!st.coherent) { EXPECT_TRUE(isValid(pipeline.viewPoints(), pipeline.slabs(), s.slicing)); }
    }
    // The same view again re-uses the coherent meshes; with coherent frames off it re-slices and gives what
    // a pipeline that never kept anything gives.
    EXPECT_TRUE(pipeline.render(camera, c).reusedMeshes);
    camera = orbited(camera, 1.0);
    ASSERT_TRUE(pipeline.render(camera, c).coherent);
    EXPECT_TRUE(pipeline.render(camera, c).reusedMeshes);
    s.coherentFrames = false;
    pipeline.setSettings(s);
    RecordingConsumer last, fresh;
    const FrameStats st = pipeline.render(camera, last);
    EXPECT_FALSE(st.coherent);
    EXPECT_FALSE(st.reusedMeshes);
    FramePipeline reference;
    reference.setVolume(volume, 0);
    reference.setSettings(s);
    reference.render(camera, fresh);
    expectSameFrames(last.slabs, fresh.slabs);
}

/// Anything but the rotation (and a perspective orbit) re-slices.
TEST(FramePipeline, Issue9AnyOtherChangeReslices) {
    const auto volume = demo(20000);
    const auto other = demo(20000, 5);
    for (int change = 0; change < 8; ++change) {
        SCOPED_TRACE(change);
        FramePipeline pipeline;
        pipeline.setVolume(volume, 0);
        PipelineSettings s = coherentSettings(2);
        pipeline.setSettings(s);
        Camera camera = isoCamera(*volume, change >= 5 ? Projection::Perspective : Projection::Orthographic);
        RecordingConsumer c;
        pipeline.render(camera, c);
        camera = orbited(camera, 0.5);
        ASSERT_TRUE(pipeline.render(camera, c).coherent);
        switch (change) {
        case 0: s.slicing.maxPointsPerSlab = 1000; break;
        case 1: s.boundary = BoundaryMode::Nearest; break;
        case 2: s.clipBox = Bounds{volume->bounds().min, volume->bounds().centre()}; break;
        case 3: pipeline.setVolume(other, 0); break;
        case 4: s.coherentFrames = false; break;
        case 5: camera.eye = camera.centre + 1.1 * (camera.eye - camera.centre); break; // perspective zoom
        case 6: camera.eye += 0.01 * camera.up; camera.centre += 0.01 * camera.up; break; // perspective pan
        case 7: camera.projection = Projection::Orthographic; break;
        }
        pipeline.setSettings(s);
        camera = orbited(camera, 0.5);
        const FrameStats st = pipeline.render(camera, c);
        ASSERT_TRUE(st.complete);
        EXPECT_FALSE(st.coherent);
        EXPECT_FALSE(st.reusedMeshes);
        EXPECT_TRUE(isValid(pipeline.viewPoints(), pipeline.slabs(), s.slicing));
    }
}

/// A coherent frame stopped half-way: no task left, and the next frame is a correct re-sliced one.
TEST(FramePipeline, Issue9CancelledCoherentFrameLeavesThePipelineConsistent) {
    const auto volume = demo(60000);
    for (int threads : {1, 2}) {
        FramePipeline pipeline, reference;
        for (FramePipeline* p : {&pipeline, &reference}) {
            p->setVolume(volume, 0);
            p->setSettings(coherentSettings(threads));
        }
        Camera camera = isoCamera(*volume);
        RecordingConsumer c;
        pipeline.render(camera, c);
        camera = orbited(camera, 0.5);
        std::stop_source stop;
        c.onSlab = [&](std::size_t n) {
            if (n == 2) stop.request_stop();
        };
        const FrameStats cancelled = pipeline.render(camera, c, stop.get_token());
        EXPECT_FALSE(cancelled.complete);
        EXPECT_EQ(c.slabs.size(), 2u);
        EXPECT_EQ(pipeline.busyTasks(), 0u);
        c.onSlab = nullptr;
        RecordingConsumer next, fresh;
        const FrameStats st = pipeline.render(camera, next);
        EXPECT_TRUE(st.complete);
        EXPECT_FALSE(st.coherent);
        EXPECT_FALSE(st.reusedMeshes);
        reference.render(camera, fresh);
        expectSameFrames(next.slabs, fresh.slabs);
        // And coherence resumes from there.
        RecordingConsumer after;
        camera = orbited(camera, 0.5);
        EXPECT_TRUE(pipeline.render(camera, after).coherent);
        expectExactCoherentFrame(pipeline, *volume, camera, after.slabs, BoundaryMode::Hull);
    }
}

/// A held frame (the viewport's) stays as it was while coherent frames repair and rebuild the meshes.
TEST(FramePipeline, Issue9HeldFramesStayUnchangedDuringCoherentFrames) {
    const auto volume = demo(20000);
    for (BoundaryMode mode : {BoundaryMode::Hull, BoundaryMode::Nearest}) {
        FramePipeline pipeline;
        pipeline.setVolume(volume, 0);
        PipelineSettings s = coherentSettings(2, mode);
        s.transferFunctionCulling = true;
        pipeline.setSettings(s);
        TransferFunction tf = bandTf(*volume);
        tf.opacities = {{0.0, 0.0}, {0.02, 0.0}, {0.05, 1.0}, {1.0, 1.0}};
        pipeline.setTransferTable(std::make_shared<const TransferTable>(tf));
        Camera camera = isoCamera(*volume);
        HoldingConsumer held[3];
        pipeline.render(camera, held[0]);
        std::vector<std::vector<RecordedSlab>> copies{copyOf(held[0].slabs)};
        for (int frame = 1; frame <= 6; ++frame) {
            camera = orbited(camera, 0.5);
            HoldingConsumer& h = held[frame % 3];
            const FrameStats st = pipeline.render(camera, h); // drops what h held two frames ago
            ASSERT_TRUE(st.coherent);
            if (mode == BoundaryMode::Hull) { EXPECT_GT(st.repairedSlabs, 0u); }
            copies.push_back(copyOf(h.slabs));
            // The two frames still held are unchanged.
            for (int back = 1; back <= 2 && frame - back >= 0; ++back)
                expectSameFrames(copyOf(held[(frame - back) % 3].slabs), copies[std::size_t(frame - back)]);
        }
    }
}

/// Coherent frames are the same on 1, 2 and 4 threads, in every boundary mode and both projections.
TEST(FramePipeline, Issue9CoherentSerialEqualsParallel) {
    const auto volume = demo(30000);
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        for (BoundaryMode mode : {BoundaryMode::Hull, BoundaryMode::Nearest, BoundaryMode::Transparent}) {
            std::vector<std::vector<std::vector<RecordedSlab>>> runs;
            for (int threads : {1, 2, 4}) {
                FramePipeline pipeline;
                pipeline.setVolume(volume, 0);
                pipeline.setSettings(coherentSettings(threads, mode));
                Camera camera = isoCamera(*volume, projection);
                std::vector<std::vector<RecordedSlab>> frames;
                for (double step : {0.0, 0.5, 0.5, 3.0, 0.5}) {
                    camera = orbited(camera, step);
                    RecordingConsumer c;
                    const FrameStats st = pipeline.render(camera, c);
                    EXPECT_EQ(st.coherent, step > 0.0);
                    frames.push_back(std::move(c.slabs));
                }
                runs.push_back(std::move(frames));
            }
            for (std::size_t r = 1; r < runs.size(); ++r)
                for (std::size_t f = 0; f < runs[0].size(); ++f) expectSameFrames(runs[r][f], runs[0][f]);
        }
    }
}

} // namespace
} // namespace slabcast
