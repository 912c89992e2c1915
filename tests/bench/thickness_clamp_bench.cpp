// SPDX-License-Identifier: BSD-3-Clause
// What clamping each slab to the data's depth range per pixel buys (CpuCompositor::setDepthExtent, the depth
// range from the exact reference): RMSE against the reference with and without the clamp, per data set, view
// and boundary mode, at the default slicing. Run: build/tests/bench/thickness_clamp_bench
#include "bench_support.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "pipeline/frame_pipeline.h"
#include "reference/image_metrics.h"
#include "reference/reference_renderer.h"
#include "reference/tet_mesh.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"

#include <cstdio>
#include <filesystem>

using namespace slabcast;

namespace {

void row(const std::string& name, const std::shared_ptr<const Volume>& volume) {
    const TransferFunction tf = bench::accuracyTransferFunction(*volume);
    const auto table = std::make_shared<const TransferTable>(tf);
    const TetMesh mesh = TetMesh::fromVolume(*volume, 0);
    CompositorSettings cs;
    cs.width = cs.height = 256;
    for (const char* viewName : {"iso", "+z"}) {
        const Camera camera = std::string(viewName) == "iso"
                                  ? Camera::isometric(volume->bounds(), Projection::Perspective)
                                  : Camera::axisView(volume->bounds(), ViewAxis::PlusZ, Projection::Perspective);
        auto extent = std::make_shared<DepthExtent>();
        const ImageRgba reference = ReferenceRenderer::render(mesh, camera, tf, cs, nullptr, extent.get());
        std::printf("| %s | %s |", name.c_str(), viewName);
        for (BoundaryMode mode : {BoundaryMode::Hull, BoundaryMode::Nearest, BoundaryMode::Transparent}) {
            FramePipeline pipeline;
            PipelineSettings ps;
            ps.boundary = mode;
            pipeline.setSettings(ps);
            pipeline.setVolume(volume);
            pipeline.setTransferTable(table);
            CpuCompositor cpu(cs);
            cpu.setTransferTable(table);
            const double plain = compareImages(renderFrame(pipeline, cpu, camera, 256, 256), reference).rmse;
            cpu.setDepthExtent(extent);
            const double clamped = compareImages(renderFrame(pipeline, cpu, camera, 256, 256), reference).rmse;
            std::printf(" %.4f -> %.4f |", plain, clamped);
        }
        std::printf("\n");
        std::fflush(stdout);
    }
}

} // namespace

int main() {
    std::printf("RMSE against the exact reference without -> with the per-pixel clamp; 256x256, perspective, "
                "default slicing (25 slabs), first field, ramp transfer function\n\n"
                "| data | view | hull | nearest | transparent |\n|---|---|---|---|---|\n");
    const std::filesystem::path data(SLABCAST_SHARED_DATA);
    for (const char* f : {"post/post.vtk", "fire_ug/fire_ug.vtu", "bluntfin/bluntfin_tets.vtu", "enzo_amr/enzo_points.csv"}) {
        if (!std::filesystem::exists(data / f)) continue;
        row(f, std::make_shared<const Volume>(readVolume(data / f)));
    }
    DemoOptions d;
    d.points = 50000;
    row("halos 50K", std::make_shared<const Volume>(generateDemoScene(d)));
    return 0;
}
