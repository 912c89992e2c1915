// SPDX-License-Identifier: BSD-3-Clause
// Clamping each slab to the data's depth range per pixel (CpuCompositor::setDepthExtent) removes one of the
// previewer's biases at silhouettes: a slab counting its whole thickness where a ray enters or leaves the data
// part-way through it. What remains is coverage: a slab's mesh lies on its mid-plane, so a ray that crosses
// the data inside the slab's depth but outside the mid-plane's cross-section gets nothing.
#include "pipeline/frame_pipeline.h"
#include "reference/image_metrics.h"
#include "reference/reference_renderer.h"
#include "reference/tet_mesh.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace slabcast {
namespace {

std::shared_ptr<const Volume> cube(int n) {
    std::vector<glm::dvec3> points;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k)
                points.push_back(glm::dvec3(i, j, k) * (2.0 / (n - 1)) - 1.0);
    auto v = std::make_shared<Volume>();
    v->setPositions(points);
    v->addField("f", std::vector<float>(points.size(), 0.5f));
    v->finalize(false);
    return v;
}

TEST(ThicknessClamp, ConstantCubeMatchesTheReferenceEverywhere) {
    const auto volume = cube(7);
    TransferFunction tf;
    tf.colors = {{0.0, {0.9, 0.6, 0.2}}, {1.0, {0.9, 0.6, 0.2}}};
    tf.opacities = {{0.0, 0.6}, {1.0, 0.6}};
    tf.unitDistance = 1.0;
    const TetMesh mesh = TetMesh::fromVolume(*volume, 0);
    CompositorSettings cs;
    cs.width = cs.height = 96;
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        const Camera camera = Camera::isometric(volume->bounds(), projection);
        auto extent = std::make_shared<DepthExtent>();
        const ImageRgba reference = ReferenceRenderer::render(mesh, camera, tf, cs, nullptr, extent.get());
        FramePipeline pipeline;
        PipelineSettings ps;
        ps.boundary = BoundaryMode::Nearest; // slabs cover the box: the clamp trims them to the data
        pipeline.setSettings(ps);
        pipeline.setVolume(volume);
        pipeline.setTransferTable(std::make_shared<const TransferTable>(tf));
        CpuCompositor cpu(cs);
        cpu.setTransferTable(std::make_shared<const TransferTable>(tf));
        for (Classification c : {Classification::PerFragment, Classification::PerVertex}) {
            CompositorSettings s = cs;
            s.classification = c;
            cpu.setSettings(s);
            cpu.setDepthExtent(nullptr);
            const ImageRgba plain = renderFrame(pipeline, cpu, camera, cs.width, cs.height);
            cpu.setDepthExtent(extent);
            const ImageRgba clamped = renderFrame(pipeline, cpu, camera, cs.width, cs.height);
            const ImageDifference a = compareImages(plain, reference), b = compareImages(clamped, reference);
            std::printf("  %s, %s: RMSE %.4f -> %.2e with the clamp (max %.3f -> %.2e)\n",
                        projection == Projection::Perspective ? "perspective" : "orthographic",
                        c == Classification::PerVertex ? "per vertex" : "per fragment", a.rmse, b.rmse, a.maxError,
                        b.maxError);
            EXPECT_GT(a.rmse, 0.01) << "the silhouette bias is there without the clamp";
            EXPECT_LT(b.rmse, 0.85 * a.rmse) << "the clamp removes part of it";
            // Rays that miss the data draw nothing with the clamp.
            for (std::size_t i = 0; i < clamped.pixelCount(); ++i)
                if (!(extent->front[i] >= extent->back[i])) {
                    ASSERT_EQ(clamped.pixels()[i].w, 0.0f);
                }
        }
    }
}

} // namespace
} // namespace slabcast
