// SPDX-License-Identifier: BSD-3-Clause
// Reading the real data sets and generating the demo scenes, in points per second. The real files are
// skipped when ../shared/data is absent. Run: build/tests/bench/io_bench --benchmark_min_time=1
#include "data/volume.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

void readFile(benchmark::State& state, const char* relative) {
    const std::filesystem::path path = std::filesystem::path(SLABCAST_SHARED_DATA) / relative;
    if (!std::filesystem::exists(path)) {
        state.SkipWithError("real data not found under " SLABCAST_SHARED_DATA);
        return;
    }
    std::size_t points = 0;
    for (auto _ : state) {
        const slabcast::Volume v = slabcast::readVolume(path);
        points = v.pointCount();
        benchmark::DoNotOptimize(v.positions.data());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * points));
    state.counters["points"] = static_cast<double>(points);
}

void generate(benchmark::State& state, slabcast::DemoScene scene) {
    slabcast::DemoOptions options;
    options.scene = scene;
    options.points = static_cast<std::size_t>(state.range(0));
    for (auto _ : state) {
        const slabcast::Volume v = slabcast::generateDemoScene(options);
        benchmark::DoNotOptimize(v.positions.data());
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
}

} // namespace

BENCHMARK_CAPTURE(readFile, bluntfin_plot3d, "bluntfin/bluntfinxyz.bin")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readFile, bluntfin_tets_vtu, "bluntfin/bluntfin_tets.vtu")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readFile, fire_ug_vtu, "fire_ug/fire_ug.vtu")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readFile, post_legacy_vtk, "post/post.vtk")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readFile, enzo_hierarchy, "enzo_amr/DD0010/moving7_0010.hierarchy")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readFile, enzo_points_csv, "enzo_amr/enzo_points.csv")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generate, halos, slabcast::DemoScene::Halos)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generate, marschner_lobb, slabcast::DemoScene::MarschnerLobb)->Arg(1000000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
