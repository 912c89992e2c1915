// SPDX-License-Identifier: BSD-3-Clause
// What the occupancy costs: a new view (the pipeline meshes anew, then the frame is composited and read back)
// with and without the data's boundary surface, CPU and GL compositors, interleaved run by run so that the
// ratio survives a noisy machine; median of --repeats. The session's defaults (nearest, 25 slabs).
//
// Run (one line): xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" env QT_QPA_PLATFORM=xcb
//        build/tests/bench/occupancy_bench [--repeats 7] [--points 1000000] [--size 512x512]
// (without a display only the CPU compositor runs). Prints a Markdown table (core/render/occupancy.md's).
#include "bench_support.h"
#include "gl_bench_support.h"
#include "data/boundary_surface.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "model/session.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
#include "render/gl_compositor.h"

#include <QGuiApplication>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

using namespace slabcast;
using namespace slabcast::bench;

namespace {

struct DataSet {
    std::string name;
    std::shared_ptr<const Volume> volume;
};

// One new view: meshed from scratch, composited, read back (which waits for a GL compositor to finish).
double newView(FramePipeline& pipeline, ImageCompositor& compositor, const Camera& camera, ImageRgba& image) {
    const auto t0 = Clock::now();
    pipeline.invalidate();
    pipeline.render(camera, compositor);
    compositor.readImage(image);
    return secondsSince(t0);
}

} // namespace

int main(int argc, char** argv) {
    int repeats = 7, width = 512, height = 512;
    std::vector<std::size_t> sizes{1'000'000};
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--repeats") repeats = std::atoi(argv[i + 1]);
        else if (a == "--points") sizes = parseList(argv[i + 1]);
        else if (a == "--size" && std::sscanf(argv[i + 1], "%dx%d", &width, &height) != 2) return 2;
    }
    BenchGl benchGl(argc, argv);
    std::unique_ptr<GlCompositor>& gl = benchGl.gl;

    std::vector<DataSet> sets;
    for (std::size_t n : sizes) {
        DemoOptions d;
        d.points = n;
        sets.push_back({"halos " + std::to_string(n / 1000) + "K (hull)", std::make_shared<const Volume>(generateDemoScene(d))});
    }
    for (const char* file : {"bluntfin/bluntfin_tets.vtu", "fire_ug/fire_ug.vtu"}) {
        const std::filesystem::path path = std::filesystem::path(SLABCAST_SHARED_DATA) / file;
        if (std::filesystem::exists(path)) sets.push_back({path.filename().string(), std::make_shared<const Volume>(readVolume(path))});
        else std::fprintf(stderr, "skipping %s: not found\n", path.c_str());
    }

    const Session defaults;
    std::printf("%dx%d, perspective isometric, %s boundary, %d target slabs, a new view (mesh + composite + read "
                "back) without and with the occupancy, interleaved, median of %d; GL: %s\n\n",
                width, height, boundaryModeName(defaults.boundary).c_str(), defaults.slicing.targetSlabCount.value_or(0),
                repeats, gl ? gl->renderer().c_str() : "not available");
    std::printf("| data | points | surface triangles | compositor | without ms | with ms | with / without | "
                "occupancy pass ms | layers |\n|---|---|---|---|---|---|---|---|---|\n");
    for (const DataSet& set : sets) {
        const auto surface = std::make_shared<const BoundarySurface>(boundaryOf(*set.volume));
        const TransferFunction tf = accuracyTransferFunction(*set.volume);
        const auto table = std::make_shared<const TransferTable>(tf);
        FramePipeline pipeline;
        PipelineSettings ps;
        ps.boundary = defaults.boundary;
        ps.slicing = defaults.slicing;
        pipeline.setSettings(ps);
        pipeline.setVolume(set.volume, 0);
        pipeline.setTransferTable(table);
        const Camera camera = Camera::isometric(set.volume->bounds(), Projection::Perspective);
        CompositorSettings cs;
        cs.width = width;
        cs.height = height;
        CpuCompositor cpu(cs);
        cpu.setTransferTable(table);
        std::vector<ImageCompositor*> compositors{&cpu};
        if (gl) {
            gl->setSettings(cs);
            gl->setTransferTable(table);
            compositors.push_back(gl.get());
        }
        for (ImageCompositor* compositor : compositors) {
            ImageRgba image;
            compositor->setBoundary(surface);
            newView(pipeline, *compositor, camera, image); // warm-up: allocations, uploads
            std::vector<double> without, with, pass;
            int layers = 0;
            for (int r = 0; r < repeats; ++r) {
                // Alternate which runs first: whichever follows the other may find its caches warm.
                for (int k = 0; k < 2; ++k) {
                    const bool on = (k == 0) == (r % 2 == 0);
                    compositor->setBoundary(on ? surface : nullptr);
                    const double s = newView(pipeline, *compositor, camera, image);
                    (on ? with : without).push_back(s);
                    if (on) {
                        pass.push_back(compositor->occupancyStats().seconds);
                        layers = compositor->occupancyStats().layers;
                    }
                }
            }
            const double off = median(without), on = median(with);
            std::printf("| %s | %zu | %zu | %s | %.1f | %.1f | %.3f | %.1f | %s |\n", set.name.c_str(),
                        set.volume->pointCount(), surface->triangleCount(), compositor == &cpu ? "cpu" : "gl",
                        1e3 * off, 1e3 * on, on / off, 1e3 * median(pass),
                        compositor == &cpu ? "-" : std::to_string(layers).c_str());
            std::fflush(stdout);
            compositor->setBoundary(nullptr);
        }
    }
    return 0;
}
