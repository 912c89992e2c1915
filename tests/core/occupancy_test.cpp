// SPDX-License-Identifier: BSD-3-Clause
// Occupancy (issue 17): with the data's boundary surface, each slab counts per pixel only the part of its depth
// that lies inside the data (CpuCompositor::setBoundary). Rays that miss the data draw nothing -- through a
// ring's hole, between two blocks, in a notch -- and a convex block gives what the exact reference's depth
// clamp gives; against the exact reference the picture gets closer wherever the data is not convex.
#include "data/boundary_surface.h"
#include "pipeline/frame_pipeline.h"
#include "reference/image_metrics.h"
#include "reference/reference_renderer.h"
#include "reference/tet_mesh.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"
#include "test_blocks.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

namespace slabcast {
namespace {

using test::block;
using test::constantTf;


/// A pipeline and a CPU compositor on `volume`, with constantTf(0.8).
struct Preview {
    FramePipeline pipeline;
    CpuCompositor cpu;
    explicit Preview(const std::shared_ptr<const Volume>& volume, const CompositorSettings& cs = {}) : cpu(cs) {
        const auto table = std::make_shared<const TransferTable>(constantTf(0.8));
        pipeline.setVolume(volume);
        pipeline.setTransferTable(table);
        cpu.setTransferTable(table);
    }
};

struct Renders {
    ImageRgba plain, clamped, occupied, reference;
    DepthExtent extent;
};

/// The previewer without and with the reference's depth clamp and with the occupancy, and the exact reference.
Renders renderAll(const std::shared_ptr<const Volume>& volume, const Camera& camera, int side,
                  BoundaryMode boundary, Classification classification = Classification::PerFragment) {
    const TransferFunction tf = constantTf(0.8);
    CompositorSettings cs;
    cs.width = cs.height = side;
    cs.classification = classification;
    Renders r;
    auto extent = std::make_shared<DepthExtent>();
    r.reference = ReferenceRenderer::render(TetMesh::fromVolume(*volume, 0), camera, tf, cs, nullptr, extent.get());
    r.extent = *extent;
    FramePipeline pipeline;
    PipelineSettings ps;
    ps.boundary = boundary;
    pipeline.setSettings(ps);
    pipeline.setVolume(volume);
    const auto table = std::make_shared<const TransferTable>(tf);
    pipeline.setTransferTable(table);
    CpuCompositor cpu(cs);
    cpu.setTransferTable(table);
    r.plain = renderFrame(pipeline, cpu, camera, side, side);
    cpu.setDepthExtent(extent);
    r.clamped = renderFrame(pipeline, cpu, camera, side, side);
    cpu.setBoundary(std::make_shared<const BoundarySurface>(boundaryOfCells(*volume)));
    r.occupied = renderFrame(pipeline, cpu, camera, side, side);
    return r;
}

/// Pixels whose ray misses the data (by the exact reference) that the image draws on.
std::size_t drawnWhereTheRayMisses(const ImageRgba& image, const DepthExtent& extent) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < image.pixelCount(); ++i)
        if (!(extent.front[i] >= extent.back[i]) && image.pixels()[i].w != 0.0f) ++n;
    return n;
}

std::size_t missingRays(const DepthExtent& extent) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < extent.front.size(); ++i) n += !(extent.front[i] >= extent.back[i]);
    return n;
}

void report(const char* what, const Renders& r) {
    const ImageDifference plain = compareImages(r.plain, r.reference), clamped = compareImages(r.clamped, r.reference),
                          occupied = compareImages(r.occupied, r.reference);
    std::printf("  %s: RMSE against the reference %.4f plain, %.4f with the reference's depth clamp, %.4f with the "
                "occupancy (max %.3f, %.3f, %.3f); rays that miss: %zu, drawn on by the plain preview %zu\n",
                what, plain.rmse, clamped.rmse, occupied.rmse, plain.maxError, clamped.maxError, occupied.maxError,
                missingRays(r.extent), drawnWhereTheRayMisses(r.plain, r.extent));
}

TEST(Occupancy, ConvexBlockMatchesTheReferenceDepthClamp) {
    // One interval per ray: the occupancy is the exact reference's clamp, computed from the mesh alone.
    const auto volume = block(7, glm::dvec3(2.0), [](int, int, int) { return false; });
    for (Projection projection : {Projection::Orthographic, Projection::Perspective})
        for (Classification c : {Classification::PerFragment, Classification::PerVertex}) {
            const Renders r = renderAll(volume, Camera::isometric(volume->bounds(), projection), 96,
                                        BoundaryMode::Nearest, c);
            report(projection == Projection::Perspective ? "block, perspective" : "block, orthographic", r);
            const ImageDifference d = compareImages(r.occupied, r.clamped);
            EXPECT_LT(d.rmse, 2e-3);
            EXPECT_EQ(drawnWhereTheRayMisses(r.occupied, r.extent), 0u);
            EXPECT_LT(compareImages(r.occupied, r.reference).rmse, 0.85 * compareImages(r.plain, r.reference).rmse);
        }
}

TEST(Occupancy, RaysThroughARingsHoleDrawNothing) {
    // A square ring (a 3x3 block of cells without its centre), seen along its axis and obliquely: the convex
    // slab meshes cover the hole; with the occupancy nothing is drawn there.
    const auto ring = block(4, glm::dvec3(3.0, 3.0, 1.0), [](int i, int j, int) { return i == 1 && j == 1; });
    for (const Camera& camera : {Camera::axisView(ring->bounds(), ViewAxis::MinusZ, Projection::Orthographic),
                                 Camera::axisView(ring->bounds(), ViewAxis::MinusZ, Projection::Perspective)}) {
        const Renders r = renderAll(ring, camera, 96, BoundaryMode::Hull);
        report("ring along its axis", r);
        ASSERT_GT(missingRays(r.extent), 500u) << "the hole is seen";
        EXPECT_GT(drawnWhereTheRayMisses(r.plain, r.extent), 300u) << "the paper's method fills the hole";
        EXPECT_EQ(drawnWhereTheRayMisses(r.occupied, r.extent), 0u);
        EXPECT_LT(compareImages(r.occupied, r.reference).rmse, 0.5 * compareImages(r.plain, r.reference).rmse);
    }
}

TEST(Occupancy, GapsBetweenBlocksAndInANotchDrawNothing) {
    // Two blocks apart along x, seen from the front (the gap between them on screen) and along x (one behind the
    // other: each ray crosses both, with the gap between them along the ray); an L-shaped block seen into its
    // notch.
    const auto twoBlocks = block(6, glm::dvec3(5.0, 1.0, 1.0), [](int i, int, int) { return i >= 1 && i <= 3; });
    const auto lShape = block(5, glm::dvec3(2.0), [](int i, int j, int) { return i >= 2 && j >= 2; });
    struct Case {
        const char* name;
        std::shared_ptr<const Volume> volume;
        Camera camera;
    };
    const Case cases[] = {
        {"two blocks, front", twoBlocks, Camera::axisView(twoBlocks->bounds(), ViewAxis::MinusZ, Projection::Perspective)},
        {"two blocks, one behind the other", twoBlocks,
         Camera::axisView(twoBlocks->bounds(), ViewAxis::MinusX, Projection::Orthographic)},
        {"L shape, into the notch", lShape, Camera::isometric(lShape->bounds(), Projection::Perspective)},
    };
    for (const Case& c : cases) {
        const Renders r = renderAll(c.volume, c.camera, 96, BoundaryMode::Hull);
        report(c.name, r);
        EXPECT_EQ(drawnWhereTheRayMisses(r.occupied, r.extent), 0u) << c.name;
        // A ray through both blocks: the reference's clamp (first entry to last exit) counts the gap, the
        // occupancy does not.
        EXPECT_LE(compareImages(r.occupied, r.reference).rmse, 1.001 * compareImages(r.clamped, r.reference).rmse + 1e-6)
            << c.name;
        EXPECT_LT(compareImages(r.occupied, r.reference).rmse, compareImages(r.plain, r.reference).rmse) << c.name;
    }
}

TEST(Occupancy, ClipBoxCutsTheDataAsASmallerBlock) {
    // A 2 x 2 x 2 block clipped to z <= 1 (a plane of its lattice) against the exact reference of the 2 x 2 x 1
    // block of the same points: the occupancy is the inside of the surface and of the box, so nothing is drawn
    // where a ray misses the smaller block, and the clipped picture is as close to its reference as the smaller
    // block's own (closer, in fact: the larger block's slab polygons cover more of each slab's silhouette).
    const auto big = block(7, glm::dvec3(2.0), [](int, int, int) { return false; });
    const auto small = block(4, glm::dvec3(2.0, 2.0, 1.0), [](int, int, int) { return false; });
    Bounds box;
    box.extend(glm::dvec3(-1.0, -1.0, -1.0));
    box.extend(glm::dvec3(3.0, 3.0, 1.0));
    const TransferFunction tf = constantTf(0.8);
    const auto table = std::make_shared<const TransferTable>(tf);
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        const Camera camera = Camera::isometric(big->bounds(), projection);
        const auto render = [&](const std::shared_ptr<const Volume>& volume, bool clip) {
            FramePipeline pipeline;
            PipelineSettings ps;
            ps.boundary = BoundaryMode::Nearest;
            if (clip) ps.clipBox = box;
            pipeline.setSettings(ps);
            pipeline.setVolume(volume);
            pipeline.setTransferTable(table);
            CpuCompositor cpu;
            cpu.setTransferTable(table);
            cpu.setBoundary(std::make_shared<const BoundarySurface>(boundaryOfCells(*volume)));
            return renderFrame(pipeline, cpu, camera, 80, 80);
        };
        CompositorSettings cs;
        cs.width = cs.height = 80;
        DepthExtent extent;
        const ImageRgba reference = ReferenceRenderer::render(TetMesh::fromVolume(*small, 0), camera, tf, cs, nullptr,
                                                              &extent);
        const ImageRgba clipped = render(big, true), own = render(small, false), whole = render(big, false);
        const double clippedError = compareImages(clipped, reference).rmse;
        std::printf("  clipped block against the smaller block's reference: RMSE %.4f (the smaller block's own "
                    "picture %.4f, the whole block %.4f)\n",
                    clippedError, compareImages(own, reference).rmse, compareImages(whole, reference).rmse);
        EXPECT_EQ(drawnWhereTheRayMisses(clipped, extent), 0u);
        EXPECT_LE(clippedError, 1.05 * compareImages(own, reference).rmse);
        EXPECT_LT(clippedError, 0.25 * compareImages(whole, reference).rmse);
    }
}

TEST(Occupancy, SlabsCoveringTheirWholeDepthMissNoRayThatCrossesTheData) {
    // A block seen obliquely in perspective: a ray that enters it through a side face within a slab's depth but
    // outside the slab's mid-plane cut gets nothing from that slab; with coverSlabDepth every slab's polygon
    // covers the box within its depth, and the occupancy trims it to the data.
    const auto volume = block(6, glm::dvec3(2.0, 1.5, 1.0), [](int, int, int) { return false; });
    const TransferFunction tf = constantTf(0.8);
    const auto table = std::make_shared<const TransferTable>(tf);
    const auto surface = std::make_shared<const BoundarySurface>(boundaryOfCells(*volume));
    for (Projection projection : {Projection::Perspective, Projection::Orthographic}) {
        const Camera camera = Camera::isometric(volume->bounds(), projection);
        CompositorSettings cs;
        cs.width = cs.height = 96;
        DepthExtent extent;
        const ImageRgba reference =
            ReferenceRenderer::render(TetMesh::fromVolume(*volume, 0), camera, tf, cs, nullptr, &extent);
        const auto render = [&](bool cover) {
            FramePipeline pipeline;
            PipelineSettings ps;
            ps.boundary = BoundaryMode::Nearest;
            ps.coverSlabDepth = cover;
            pipeline.setSettings(ps);
            pipeline.setVolume(volume);
            pipeline.setTransferTable(table);
            CpuCompositor cpu(cs);
            cpu.setTransferTable(table);
            cpu.setBoundary(surface);
            return renderFrame(pipeline, cpu, camera, cs.width, cs.height);
        };
        // Pixels whose ray crosses more than a hundredth of the block that the preview leaves a tenth short.
        const auto shortRays = [&](const ImageRgba& image) {
            std::size_t n = 0;
            for (std::size_t i = 0; i < image.pixelCount(); ++i)
                n += reference.pixels()[i].w > 0.05f && image.pixels()[i].w < 0.9f * reference.pixels()[i].w;
            return n;
        };
        const ImageRgba midPlane = render(false), whole = render(true);
        const double midError = compareImages(midPlane, reference).rmse, wholeError = compareImages(whole, reference).rmse;
        std::printf("  %s: rays a tenth short %zu (mid-plane cuts) -> %zu (whole depth); RMSE %.4f -> %.4f\n",
                    projection == Projection::Perspective ? "perspective" : "orthographic", shortRays(midPlane),
                    shortRays(whole), midError, wholeError);
        EXPECT_EQ(drawnWhereTheRayMisses(whole, extent), 0u);
        EXPECT_LT(shortRays(whole), shortRays(midPlane) / 4 + 1);
        EXPECT_LT(wholeError, midError);
        // A constant field: every pixel is 1 - exp(-sigma L) of its exact chord, as the reference computes it.
        EXPECT_LT(compareImages(whole, reference).maxError, 2e-3);
    }
}

TEST(Occupancy, TilesOfAFrameEqualTheWholeFrame) {
    const auto ring = block(4, glm::dvec3(3.0, 3.0, 1.0), [](int i, int j, int) { return i == 1 && j == 1; });
    const Camera camera = Camera::isometric(ring->bounds(), Projection::Perspective);
    Preview preview(ring);
    auto& [pipeline, cpu] = preview;
    cpu.setBoundary(std::make_shared<const BoundarySurface>(boundaryOfCells(*ring)));
    const ImageRgba whole = renderFrame(pipeline, cpu, camera, 100, 80);
    FrameTiling tiling;
    tiling.maxTileSide = 33;
    FrameExportResult result;
    const ImageRgba tiled = renderFrame(pipeline, cpu, camera, 100, 80, tiling, {}, {}, &result);
    EXPECT_GT(result.tiles, 4);
    const ImageDifference d = compareImages(tiled, whole);
    EXPECT_LT(d.rmse, 1e-3);
    EXPECT_LT(d.maxError, 0.05);
}

TEST(Occupancy, EyeInsideTheDataSeesDataEverywhere) {
    // A perspective eye in the middle of a block: every ray starts inside (an odd count of crossings in front
    // of the eye), so every pixel is drawn, and none gets more than the path to the block's far side.
    const auto volume = block(9, glm::dvec3(4.0), [](int, int, int) { return false; });
    Camera camera = Camera::isometric(volume->bounds(), Projection::Perspective);
    camera.eye = volume->bounds().centre() + glm::dvec3(0.3, 0.2, 0.1);
    camera.centre = camera.eye + glm::dvec3(-1.0, -0.5, -0.8);
    CompositorSettings cs;
    cs.width = cs.height = 48;
    Preview preview(volume, cs);
    auto& [pipeline, cpu] = preview;
    cpu.setBoundary(std::make_shared<const BoundarySurface>(boundaryOfCells(*volume)));
    const ImageRgba image = renderFrame(pipeline, cpu, camera, cs.width, cs.height);
    std::size_t drawn = 0;
    for (const glm::vec4& p : image.pixels()) drawn += p.w > 0.0f;
    EXPECT_GT(drawn, image.pixelCount() * 9 / 10);
    // The longest path inside is the block's diagonal, 4 sqrt(3): alpha at most 1 - exp(-0.8 x that).
    for (const glm::vec4& p : image.pixels()) EXPECT_LE(p.w, 1.0f - std::exp(-0.8f * 4.0f * std::sqrt(3.0f)) + 1e-4f);
}

TEST(Occupancy, WithoutASurfaceNothingChanges) {
    const auto volume = block(5, glm::dvec3(2.0), [](int, int, int) { return false; });
    const Camera camera = Camera::isometric(volume->bounds(), Projection::Perspective);
    Preview preview(volume);
    auto& [pipeline, cpu] = preview;
    const ImageRgba before = renderFrame(pipeline, cpu, camera, 64, 64);
    cpu.setBoundary(std::make_shared<const BoundarySurface>()); // empty: off
    const ImageRgba empty = renderFrame(pipeline, cpu, camera, 64, 64);
    cpu.setBoundary(nullptr);
    const ImageRgba after = renderFrame(pipeline, cpu, camera, 64, 64);
    EXPECT_EQ(compareImages(before, empty).maxError, 0.0);
    EXPECT_EQ(compareImages(before, after).maxError, 0.0);
}

// The crossings are computed on a thread of their own beside the pipeline (CpuCompositor::beginFrame): one
// compositor thread (everything inline) and two give the same image bit for bit, and a frame left open with its
// crossings still being computed can be begun again or destroyed.
TEST(Occupancy, CrossingsBesideThePipelineChangeNothingAndAnOpenFrameIsSafe) {
    const auto volume = block(6, glm::dvec3(3.0, 2.0, 1.0), [](int i, int j, int) { return i == 2 && j == 1; });
    const Camera camera = Camera::isometric(volume->bounds(), Projection::Perspective);
    const auto surface = std::make_shared<const BoundarySurface>(boundaryOfCells(*volume));
    ImageRgba images[2];
    for (int threads : {1, 2}) {
        CompositorSettings cs;
        cs.threads = threads;
        Preview preview(volume, cs);
        preview.cpu.setBoundary(surface);
        images[threads - 1] = renderFrame(preview.pipeline, preview.cpu, camera, 96, 80);
        EXPECT_TRUE(preview.cpu.occupancyStats().on);
        EXPECT_GT(preview.cpu.occupancyStats().crossings, 0u);
    }
    EXPECT_EQ(compareImages(images[0], images[1]).maxError, 0.0);
    double alpha = 0.0;
    for (const glm::vec4& p : images[1].pixels()) alpha += p.w;
    EXPECT_GT(alpha, 1.0); // it drew something

    CompositorSettings cs;
    cs.threads = 2;
    cs.width = 96;
    cs.height = 80;
    Preview preview(volume, cs);
    preview.cpu.setBoundary(surface);
    FrameInfo frame;
    frame.camera = camera;
    frame.view = camera.viewMatrix();
    frame.bounds = volume->bounds();
    frame.depth = camera.nearFar(volume->bounds());
    preview.cpu.beginFrame(frame); // left open, as when the pipeline throws
    EXPECT_EQ(compareImages(renderFrame(preview.pipeline, preview.cpu, camera, 96, 80), images[1]).maxError, 0.0);
    auto abandoned = std::make_unique<CpuCompositor>(cs);
    abandoned->setTransferTable(std::make_shared<const TransferTable>(constantTf(0.8)));
    abandoned->setBoundary(surface);
    abandoned->beginFrame(frame);
    abandoned.reset(); // destroyed with its crossings possibly still being computed
}

TEST(Occupancy, Issue17ConcaveHullOfAnLShapedCloudDrawsNothingInItsNotch) {
    // The points of an L-shaped block without its cells (a point cloud): the convex hull fills the notch, the
    // concave hull (alpha 1.5 lattice spacings: every lattice cube inside, no tetrahedron across the notch
    // but a chamfer at its inner corner) leaves it empty. The exact reference renders the L's cells.
    const auto lShape = block(17, glm::dvec3(2.0), [](int i, int j, int) { return i >= 8 && j >= 8; });
    auto points = std::make_shared<Volume>(*lShape);
    points->cells = {};
    const Camera camera = Camera::isometric(lShape->bounds(), Projection::Perspective);
    const int side = 96;
    const TransferFunction tf = constantTf(0.8);
    CompositorSettings cs;
    cs.width = cs.height = side;
    DepthExtent extent;
    const ImageRgba reference = ReferenceRenderer::render(TetMesh::fromVolume(*lShape, 0), camera, tf, cs, nullptr, &extent);
    Preview preview(points, cs);
    auto& [pipeline, cpu] = preview;
    PipelineSettings ps;
    ps.boundary = BoundaryMode::Nearest;
    ps.coverSlabDepth = true;
    pipeline.setSettings(ps);
    const double spacing = 2.0 / 16.0;
    const auto concave = std::make_shared<const BoundarySurface>(concaveHullOfPoints(*points, 2.25 * spacing * spacing));
    const auto convex = std::make_shared<const BoundarySurface>(convexHullOfPoints(*points));
    ASSERT_EQ(concave->source, BoundarySurface::Source::ConcaveHull);
    cpu.setBoundary(convex);
    const ImageRgba withConvex = renderFrame(pipeline, cpu, camera, side, side);
    cpu.setBoundary(concave);
    const ImageRgba withConcave = renderFrame(pipeline, cpu, camera, side, side);
    const std::size_t convexMisses = drawnWhereTheRayMisses(withConvex, extent),
                      concaveMisses = drawnWhereTheRayMisses(withConcave, extent);
    const double convexError = compareImages(withConvex, reference).rmse,
                 concaveError = compareImages(withConcave, reference).rmse;
    std::printf("  L-shaped cloud: pixels drawn where the ray misses the L: %zu with the convex hull, %zu with the "
                "concave hull (of %zu); RMSE against the reference %.4f and %.4f\n",
                convexMisses, concaveMisses, missingRays(extent), convexError, concaveError);
    EXPECT_GT(convexMisses, 100u); // the notch, filled
    EXPECT_LE(concaveMisses, convexMisses / 20); // at most the chamfer's silhouette
    EXPECT_LT(concaveError, 0.5 * convexError);
}

} // namespace
} // namespace slabcast
