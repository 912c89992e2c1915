// SPDX-License-Identifier: BSD-3-Clause
// Compositing time per frame, GL (llvmpipe here) against CPU in one run, with the meshes re-used (only the
// compositor works), and the time of a tiled 8192 x 8192 EXR export. Needs a display for GL:
//   xvfb-run -a -s "-screen 0 1280x1024x24" env QT_QPA_PLATFORM=xcb build/tests/bench/compositor_bench
// Options: --repeats N (5), --points 100000,1000000, --size 1024, --export 8192 (0 skips the export).
#include "bench_support.h"
#include "gl_bench_support.h"
#include "demo/demo_scenes.h"
#include "io/exr_writer.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"
#include "render/gl_compositor.h"

#include <QGuiApplication>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

using namespace slabcast;

namespace {

using namespace slabcast::bench;





} // namespace

int main(int argc, char** argv) {
    int repeats = 5, size = 1024, exportSize = 8192;
    std::vector<std::size_t> sizes{100'000, 1'000'000};
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--repeats") repeats = std::atoi(argv[i + 1]);
        else if (a == "--size") size = std::atoi(argv[i + 1]);
        else if (a == "--export") exportSize = std::atoi(argv[i + 1]);
        else if (a == "--points") sizes = parseList(argv[i + 1]);
    }
    BenchGl benchGl(argc, argv);
    std::unique_ptr<GlCompositor>& gl = benchGl.gl;
    std::printf("%dx%d, halos (temperature), target 100 slabs, hull, perspective isometric, meshes re-used; "
                "median of %d; GL: %s\n\n",
                size, size, repeats, gl ? gl->renderer().c_str() : "not available");
    std::printf("| points | triangles | classification | CPU ms (2 threads) | GL ms | CPU / GL |\n|---|---|---|---|---|---|\n");
    for (std::size_t n : sizes) {
        DemoOptions d;
        d.points = n;
        const auto volume = std::make_shared<const Volume>(generateDemoScene(d));
        const FieldStats& st = volume->fields[1].stats;
        TransferFunction tf = TransferFunction::ramp(st.min, st.max, 1.0);
        tf.unitDistance = volume->bounds().diagonal() / 20.0;
        const auto table = std::make_shared<const TransferTable>(tf);
        FramePipeline pipeline;
        PipelineSettings ps;
        ps.slicing.targetSlabCount = 100;
        pipeline.setSettings(ps);
        pipeline.setVolume(volume, 1);
        pipeline.setTransferTable(table);
        const Camera camera = Camera::isometric(volume->bounds(), Projection::Perspective);
        for (Classification c : {Classification::PerFragment, Classification::PerVertex}) {
            CompositorSettings cs;
            cs.width = cs.height = size;
            cs.classification = c;
            CpuCompositor cpu(cs);
            cpu.setTransferTable(table);
            if (gl) {
                gl->setSettings(cs);
                gl->setTransferTable(table);
            }
            FrameStats first = pipeline.render(camera, cpu); // meshes once
            std::vector<double> cpuTimes, glTimes;
            ImageRgba image;
            for (int r = 0; r < repeats; ++r) {
                auto t0 = Clock::now();
                pipeline.render(camera, cpu);
                cpuTimes.push_back(secondsSince(t0));
                if (gl) {
                    t0 = Clock::now();
                    pipeline.render(camera, *gl);
                    gl->readImage(image); // waits for the GPU (llvmpipe: the CPU) to finish
                    glTimes.push_back(secondsSince(t0));
                }
            }
            const double cpuMs = 1e3 * median(cpuTimes), glMs = 1e3 * median(glTimes);
            std::printf("| %zu | %zu | %s | %.1f | %s | %s |\n", n, first.triangles,
                        c == Classification::PerFragment ? "per fragment" : "per vertex", cpuMs,
                        gl ? std::to_string(int(glMs + 0.5)).c_str() : "-",
                        gl ? (std::to_string(cpuMs / glMs).substr(0, 4)).c_str() : "-");
            std::fflush(stdout);
        }
        if (exportSize > 0 && n == sizes.back()) {
            const std::filesystem::path path = std::filesystem::temp_directory_path() / "slabcast_bench_export.exr";
            for (ImageCompositor* comp : {static_cast<ImageCompositor*>(nullptr), static_cast<ImageCompositor*>(gl.get())}) {
                CpuCompositor cpu;
                ImageCompositor& target = comp ? *comp : cpu;
                if (!comp && &target != &cpu) continue;
                CompositorSettings cs;
                cs.width = cs.height = 512;
                target.setSettings(cs);
                target.setTransferTable(table);
                const FrameExportResult r = exportFrameExr(pipeline, target, camera, exportSize, exportSize, path);
                std::printf("\nEXR export %dx%d (half, zip) with %s: %.1f s in %d tiles, %.1f MB\n", exportSize,
                            exportSize, target.name().c_str(), r.seconds, r.tiles,
                            double(std::filesystem::file_size(path)) / 1e6);
                std::filesystem::remove(path);
                if (!gl) break;
            }
        }
    }
    return 0;
}
