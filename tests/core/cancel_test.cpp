// SPDX-License-Identifier: BSD-3-Clause
// Cancelling at random moments, 100 times each: a hierarchy build, a frame (FramePipeline) and a tiled EXR
// export. Each run is stopped at a point drawn for it -- after a level of the build, a slab of the frame, a
// tile of the export -- so that it is caught mid-way whatever the machine's speed, and also by another thread
// after a random delay drawn over the length of an uncancelled run, which may come first. The random stops
// assert only what holds for every interleaving: each run ends cleanly (a cancelled result or the "cancelled"
// error), leaves no file behind and no thread running, and the next run works.
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

namespace slabcast {
namespace {

std::size_t threadCount() {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/task"))
        ++n;
    return n;
}

using Clock = std::chrono::steady_clock;

// Requests `stop` on another thread after a random delay in [0, span), runs `work`, joins.
template <typename Work>
void cancelAtRandom(std::mt19937& rng, Clock::duration span, std::stop_source& stop, Work&& work) {
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(span).count();
    const std::chrono::microseconds delay(rng() % std::uint32_t(std::clamp<long long>(us, 1, 0xffffffff)));
    std::thread canceller([&stop, delay] {
        std::this_thread::sleep_for(delay);
        stop.request_stop();
    });
    work(stop.get_token());
    canceller.join();
}

/// Forwards a frame to `next` and requests `stop` as the slab number `stopAt` (from 1) has been consumed.
class StopAtSlab : public SlabConsumer {
  public:
    StopAtSlab(SlabConsumer& next, std::stop_source& stop, std::size_t stopAt)
        : m_next(next), m_stop(stop), m_stopAt(stopAt) {}
    void beginFrame(const FrameInfo& frame) override { m_next.beginFrame(frame); }
    void consumeSlab(const MeshedSlab& slab) override {
        m_next.consumeSlab(slab);
        if (++consumed == m_stopAt) m_stop.request_stop();
    }
    void endFrame(bool complete) override { m_next.endFrame(complete); }
    std::size_t consumed = 0;

  private:
    SlabConsumer& m_next;
    std::stop_source& m_stop;
    std::size_t m_stopAt;
};

TEST(CancelAtRandom, HierarchyBuild) {
    // 5,000 points in four levels (5,000 / 755 / 117 / 20): the first Delaunay graph, which nearly every run
    // builds before its stop is checked, takes tens of milliseconds, not hundreds.
    DemoOptions d;
    d.points = 5000;
    const Volume v = generateDemoScene(d);
    HierarchyOptions o;
    o.minPoints = 30;
    // An uncancelled build: its levels, and its length for the random delays.
    std::size_t levels = 0;
    o.progress = [&](std::size_t, const LevelReport&) { ++levels; };
    const auto t0 = Clock::now();
    ASSERT_TRUE(buildHierarchy(v, o).isValid());
    const auto length = Clock::now() - t0;
    ASSERT_GE(levels, 3u);

    std::mt19937 rng(3);
    int caughtEarlier = 0, cancelled = 0;
    for (int i = 0; i < 100; ++i) {
        // The stop is checked before each further level: one requested after level k < levels - 1 is honoured.
        const std::size_t stopAfter = rng() % std::uint32_t(levels - 1);
        std::stop_source stop;
        std::size_t reported = 0;
        cancelAtRandom(rng, length, stop, [&](std::stop_token token) {
            HierarchyOptions c = o;
            c.stop = token;
            c.progress = [&](std::size_t level, const LevelReport&) {
                EXPECT_EQ(level, reported) << "run " << i;
                ++reported;
                if (level == stopAfter) stop.request_stop();
            };
            try {
                const Hierarchy h = buildHierarchy(v, c);
                ADD_FAILURE() << "run " << i << ": a stop after level " << stopAfter << " of " << levels
                              << " must cancel the build, it gave " << h.levelCount() << " levels";
            } catch (const Error& e) {
                EXPECT_NE(std::string(e.what()).find("cancelled"), std::string::npos) << e.what();
                ++cancelled;
            }
        });
        EXPECT_LE(reported, stopAfter + 1) << "run " << i << ": no level after the one that stopped it";
        caughtEarlier += reported < stopAfter + 1;
    }
    std::printf("  hierarchy builds (%zu levels, %.1f ms): %d cancelled, %d of them by the random stop before "
                "their level\n",
                levels, std::chrono::duration<double, std::milli>(length).count(), cancelled, caughtEarlier);
    EXPECT_EQ(cancelled, 100);
    EXPECT_TRUE(buildHierarchy(v).isValid());
}

TEST(CancelAtRandom, FramesAndExports) {
    DemoOptions d;
    d.points = 30000;
    const auto v = std::make_shared<const Volume>(generateDemoScene(d));
    const auto table = std::make_shared<const TransferTable>(
        TransferFunction::ramp(v->fields[1].stats.min, v->fields[1].stats.max, 0.8));
    FramePipeline pipeline;
    PipelineSettings ps;
    ps.threads = 2;
    ps.parallelMinPoints = 0;
    pipeline.setSettings(ps);
    pipeline.setVolume(v, 1);
    pipeline.setTransferTable(table);
    CpuCompositor cpu;
    cpu.setTransferTable(table);
    const auto dir = test::scratchDir();
    const auto path = dir / "frame.exr";
    const Camera camera = Camera::isometric(v->bounds(), Projection::Perspective);
    FrameTiling tiling;
    tiling.maxTileSide = 40;
    constexpr int kWidth = 120, kHeight = 90;
    constexpr int kTiles = 9; // 3 x 3 tiles of at most 40 x 40

    // Uncancelled runs (they also start the pool's threads): the slabs of a frame, and the lengths of a frame
    // and an export of a new view for the random delays.
    pipeline.render(camera, cpu);
    pipeline.invalidate(); // the next frame re-meshes, as every frame below does
    auto t0 = Clock::now();
    const FrameStats full = pipeline.render(camera, cpu);
    const auto frameLength = Clock::now() - t0;
    ASSERT_TRUE(full.complete);
    ASSERT_GE(full.deliveredSlabs, 4u);
    pipeline.invalidate();
    t0 = Clock::now();
    const FrameExportResult fullExport = exportFrameExr(pipeline, cpu, camera, kWidth, kHeight, path, {}, tiling);
    const auto exportLength = Clock::now() - t0;
    ASSERT_TRUE(fullExport.complete);
    ASSERT_EQ(fullExport.tiles, kTiles);
    std::filesystem::remove(path);
    const std::size_t threadsBefore = threadCount();

    std::mt19937 rng(5);
    int stoppedFrames = 0, stoppedExports = 0, framesCaughtEarlier = 0, exportsCaughtEarlier = 0;
    for (int i = 0; i < 100; ++i) {
        Camera c = camera;
        c.eye += glm::dvec3(0.001 * i, 0.0, 0.0); // a new view: every frame re-meshes
        // A frame stopped as slab k has been consumed, k in the first half of the slabs (the views differ a
        // little, and so does their number of slabs: 40 to 45 here).
        const std::size_t atSlab = 1 + rng() % std::uint32_t(full.deliveredSlabs / 2);
        std::stop_source frameStop;
        StopAtSlab consumer(cpu, frameStop, atSlab);
        cancelAtRandom(rng, frameLength, frameStop, [&](std::stop_token stop) {
            const FrameStats stats = pipeline.render(c, consumer, stop);
            EXPECT_FALSE(stats.complete) << "run " << i << ": stopped at slab " << atSlab;
            stoppedFrames += !stats.complete;
        });
        EXPECT_LE(consumer.consumed, atSlab) << "run " << i << ": no slab after the stop";
        framesCaughtEarlier += consumer.consumed < atSlab;
        EXPECT_EQ(pipeline.busyTasks(), 0u);

        // An export stopped after tile k: mid-way for k < 9; after the last tile it completes, unless the random
        // stop came first.
        const int atTile = 1 + int(rng() % kTiles);
        std::stop_source exportStop;
        int lastTile = 0;
        const FrameProgress progress = [&](int done, int total) {
            EXPECT_EQ(total, kTiles);
            lastTile = done;
            if (done == atTile) exportStop.request_stop();
        };
        cancelAtRandom(rng, exportLength, exportStop, [&](std::stop_token stop) {
            const FrameExportResult r = exportFrameExr(pipeline, cpu, c, kWidth, kHeight, path, {}, tiling, progress, stop);
            if (atTile < kTiles) {
                EXPECT_FALSE(r.complete) << "run " << i << ": stopped after tile " << atTile;
            }
            if (!r.complete) {
                ++stoppedExports;
                EXPECT_FALSE(std::filesystem::exists(path));
            } else {
                EXPECT_TRUE(std::filesystem::exists(path));
                std::filesystem::remove(path);
            }
        });
        EXPECT_LE(lastTile, atTile) << "run " << i << ": no tile after the stop";
        exportsCaughtEarlier += lastTile < atTile;
        std::size_t files = 0;
        for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
            ++files;
        ASSERT_EQ(files, 0u) << "no temporary file left, run " << i;
    }
    std::printf("  %d of 100 frames and %d of 100 exports were stopped (%d and %d by the random stop before their "
                "slab or tile; uncancelled: %zu slabs in %.1f ms, 9 tiles in %.1f ms)\n",
                stoppedFrames, stoppedExports, framesCaughtEarlier, exportsCaughtEarlier, full.deliveredSlabs,
                std::chrono::duration<double, std::milli>(frameLength).count(),
                std::chrono::duration<double, std::milli>(exportLength).count());
    EXPECT_EQ(stoppedFrames, 100);
    EXPECT_EQ(threadCount(), threadsBefore) << "no stray thread";
    EXPECT_TRUE(pipeline.render(camera, cpu).complete);
}

} // namespace
} // namespace slabcast
