// SPDX-License-Identifier: BSD-3-Clause
// Cancelling at random moments, 100 times each: a hierarchy build, a frame (FramePipeline) and a tiled EXR
// export. Each must end cleanly (a cancelled result or the "cancelled" error), leave no file behind and no
// thread running; the next run must work.
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"
#include "test_support.h"

#include <gtest/gtest.h>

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

// Requests a stop after a random delay in [0, maxMicroseconds) on another thread, runs `work`, joins.
template <typename Work>
void cancelAtRandom(std::mt19937& rng, int maxMicroseconds, Work&& work) {
    std::stop_source stop;
    const auto delay = std::chrono::microseconds(rng() % std::uint32_t(maxMicroseconds));
    std::thread canceller([&stop, delay] {
        std::this_thread::sleep_for(delay);
        stop.request_stop();
    });
    work(stop.get_token());
    canceller.join();
}

TEST(CancelAtRandom, HierarchyBuild) {
    DemoOptions d;
    d.points = 20000;
    const Volume v = generateDemoScene(d);
    std::mt19937 rng(3);
    int cancelled = 0, completed = 0;
    for (int i = 0; i < 100; ++i) {
        cancelAtRandom(rng, 200000, [&](std::stop_token stop) {
            HierarchyOptions o;
            o.minPoints = 100;
            o.stop = stop;
            try {
                const Hierarchy h = buildHierarchy(v, o);
                EXPECT_TRUE(h.isValid());
                ++completed;
            } catch (const Error& e) {
                EXPECT_NE(std::string(e.what()).find("cancelled"), std::string::npos) << e.what();
                ++cancelled;
            }
        });
    }
    std::printf("  hierarchy builds: %d cancelled, %d completed\n", cancelled, completed);
    EXPECT_GT(cancelled, 10);
    EXPECT_TRUE(buildHierarchy(v).isValid());
}

TEST(CancelAtRandom, FramesAndExports) {
    DemoOptions d;
    d.points = 60000;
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
    std::mt19937 rng(5);
    const Camera camera = Camera::isometric(v->bounds(), Projection::Perspective);
    pipeline.render(camera, cpu); // starts the pool's threads
    const std::size_t threadsBefore = threadCount();
    int stoppedFrames = 0, stoppedExports = 0;
    for (int i = 0; i < 100; ++i) {
        Camera c = camera;
        c.eye += glm::dvec3(0.001 * i, 0.0, 0.0); // a new view: every frame re-meshes
        cancelAtRandom(rng, 60000, [&](std::stop_token stop) {
            stoppedFrames += !pipeline.render(c, cpu, stop).complete;
        });
        EXPECT_EQ(pipeline.busyTasks(), 0u);
        cancelAtRandom(rng, 60000, [&](std::stop_token stop) {
            FrameTiling tiling;
            tiling.maxTileSide = 40;
            const FrameExportResult r = exportFrameExr(pipeline, cpu, c, 120, 90, path, {}, tiling, {}, stop);
            if (!r.complete) {
                ++stoppedExports;
                EXPECT_FALSE(std::filesystem::exists(path));
            } else {
                std::filesystem::remove(path);
            }
        });
        std::size_t files = 0;
        for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
            ++files;
        ASSERT_EQ(files, 0u) << "no temporary file left, run " << i;
    }
    std::printf("  %d of 100 frames and %d of 100 exports were stopped\n", stoppedFrames, stoppedExports);
    EXPECT_GT(stoppedFrames, 10);
    EXPECT_GT(stoppedExports, 10);
    EXPECT_EQ(threadCount(), threadsBefore) << "no stray thread";
    EXPECT_TRUE(pipeline.render(camera, cpu).complete);
}

} // namespace
} // namespace slabcast
