// SPDX-License-Identifier: BSD-3-Clause
// Temporal coherence of the slab meshes (issue 9, "ideas beyond the paper"): a drag about the up axis, a few
// degrees per frame, with the slab assignment of the first frame kept. Every frame, each slab's points are
// re-projected for the new view and meshed three ways, side by side, interleaved, median of --repeats:
//   full     triangulateSlab (CGAL spatial sort + insertion), the yardstick;
//   flips    repairSlabMesh: the previous frame's triangles repaired by Lawson flips (fallback to full);
//   ordered  triangulateSlabInOrder: insertion in the first frame's spatial order, no sort.
// Reports per-frame meshing time relative to full, flips, fallbacks, and checks every result with
// isDelaunay and against full's triangles.
//
// Run: build-hB/tests/bench/coherence_bench [--repeats 3] [--points 100000,1000000] [--frames 20]
//                                           [--angles 0.5,1,2,5] [--slabs 25] [--projections ortho,persp]
//                                           [--bluntfin 1] [--per-frame 0]
// Prints Markdown tables.
//
// --pipeline 1: the same drag through FramePipeline itself, coherent frames (PipelineSettings::coherentFrames)
// against re-slicing every frame, 2 threads, default slicing, hull, a consumer that holds each frame until
// the next (as the viewport), frame by frame interleaved; then the image error of a coherent frame against
// the exact reference (RMSE, 256x256 perspective, CPU compositor) by rotation accumulated since the re-slice.
// Run: coherence_bench --pipeline 1 [--frames 12] [--points 100000,1000000] [--angles 1,2,5]
//                      [--accuracy 0,2,5,10,20] [--bluntfin 1] [--threads 2]
#include "bench_support.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "pipeline/frame_pipeline.h"
#include "pipeline/slab_mesher.h"
#include "pipeline/slab_slicer.h"
#include "pipeline/transform.h"
#include "reference/image_metrics.h"
#include "reference/reference_renderer.h"
#include "reference/tet_mesh.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

using namespace slabcast;
using namespace slabcast::bench;

namespace {

struct Options {
    int repeats = 3;
    int frames = 20;
    int slabs = kDefaultTargetSlabCount;
    std::vector<std::size_t> points{100'000, 1'000'000};
    std::vector<double> angles{0.5, 1.0, 2.0, 5.0};
    std::vector<Projection> projections{Projection::Orthographic, Projection::Perspective};
    bool bluntfin = true;
    bool perFrame = false;
    bool pipeline = false;
    int threads = 2;
    double repairStep = -1.0; ///< --repair-step: PipelineSettings::repairMaxStepDegrees (< 0: its default)
    std::vector<double> accuracy{0.0, 2.0, 5.0, 10.0, 20.0};
};

std::vector<double> parseDoubles(const char* s) {
    std::vector<double> out;
    std::string item;
    for (const char* c = s;; ++c) {
        if (*c == ',' || *c == '\0') {
            out.push_back(std::stod(item));
            item.clear();
            if (*c == '\0') break;
        } else {
            item += *c;
        }
    }
    return out;
}

// One slab of the first frame, kept for the whole drag: its points (source indices), values and mid-plane.
struct KeptSlab {
    std::vector<std::uint32_t> source;
    std::vector<float> values;
    double planeZ = 0.0; ///< absolute view-space z of the mid-plane in the first frame (perspective)
    std::vector<glm::vec2> points;
    std::vector<std::uint32_t> order; ///< spatialOrder of the first frame
    SlabMesh previous;                 ///< the last frame's mesh (from the flip path)
};

Camera orbit(const Camera& c, double degrees) {
    const glm::dmat4 r = glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::normalize(c.up));
    Camera out = c;
    out.eye = c.centre + glm::dvec3(r * glm::dvec4(c.eye - c.centre, 0.0));
    return out;
}

void project(const Volume& volume, const Camera& camera, KeptSlab& s) {
    const glm::dmat4 v = camera.viewMatrix();
    s.points.resize(s.source.size());
    for (std::size_t i = 0; i < s.source.size(); ++i) {
        const glm::dvec4 p = v * glm::dvec4(volume.absolutePosition(s.source[i]), 1.0);
        if (camera.projection == Projection::Orthographic) {
            s.points[i] = {float(p.x), float(p.y)};
        } else {
            const double k = s.planeZ / p.z;
            s.points[i] = {float(p.x * k), float(p.y * k)};
        }
    }
}

// Triangles as sorted canonical triples (smallest index first, orientation kept), to compare meshes.
std::vector<std::array<std::uint32_t, 3>> canonical(const SlabMesh& m) {
    std::vector<std::array<std::uint32_t, 3>> t(m.triangleCount());
    for (std::size_t i = 0; i < t.size(); ++i) {
        const std::uint32_t* v = &m.triangles[3 * i];
        const int k = v[0] < v[1] ? (v[0] < v[2] ? 0 : 2) : (v[1] < v[2] ? 1 : 2);
        t[i] = {v[k], v[(k + 1) % 3], v[(k + 2) % 3]};
    }
    std::sort(t.begin(), t.end());
    return t;
}

std::size_t differingTriangles(const SlabMesh& a, const SlabMesh& b) {
    const auto ta = canonical(a), tb = canonical(b);
    std::vector<std::array<std::uint32_t, 3>> diff;
    std::set_difference(ta.begin(), ta.end(), tb.begin(), tb.end(), std::back_inserter(diff));
    return diff.size() + (tb.size() > ta.size() ? tb.size() - ta.size() : 0);
}

struct Row {
    std::vector<double> full, flips, ordered; // per frame, seconds (sum over slabs of per-slab medians)
    std::size_t points = 0, slabs = 0, flipCount = 0, hullTriangles = 0, inCircle = 0;
    std::size_t inverted = 0, hull = 0, unsupported = 0, repairedSlabs = 0, slabFrames = 0;
    std::size_t reinserted = 0;
    std::size_t notDelaunay = 0, differFlips = 0, differOrdered = 0, countMismatch = 0, invertedTriangles = 0;
    double repairedFlips = 0.0, repairedFull = 0.0; // seconds, over the slabs that the flips repaired
};

Row drag(const Volume& volume, Projection projection, double degrees, const Options& o) {
    Row row;
    const Camera camera0 = Camera::isometric(volume.bounds(), projection);
    ViewPoints vp;
    transformToView(volume, volume.fields[0], camera0, vp);
    SlicingParameters sp;
    sp.targetSlabCount = o.slabs;
    const std::vector<Slab> slabs = sliceSlabs(vp, sp);
    std::vector<KeptSlab> kept;
    for (const Slab& s : slabs) {
        if (s.empty()) continue;
        KeptSlab k;
        k.source.assign(vp.index.begin() + std::ptrdiff_t(s.begin), vp.index.begin() + std::ptrdiff_t(s.end));
        k.values.assign(vp.value.begin() + std::ptrdiff_t(s.begin), vp.value.begin() + std::ptrdiff_t(s.end));
        k.planeZ = vp.origin.z + 0.5 * (s.zFar + s.zNear);
        project(volume, camera0, k);
        triangulateSlab(k.points, k.values, {}, BoundaryMode::Hull, k.previous);
        k.order = spatialOrder(k.points);
        kept.push_back(std::move(k));
    }
    row.points = vp.size();
    row.slabs = kept.size();

    SlabMesh full, flipped, ordered;
    for (int f = 1; f <= o.frames; ++f) {
        const Camera camera = orbit(camera0, degrees * f);
        double tFull = 0.0, tFlips = 0.0, tOrdered = 0.0;
        for (KeptSlab& k : kept) {
            project(volume, camera, k);
            std::vector<double> a, b, c;
            SlabRepairStats st;
            for (int r = 0; r < o.repeats; ++r) {
                for (int m = 0; m < 3; ++m) {
                    switch ((m + r) % 3) {
                    case 0: {
                        const auto t0 = Clock::now();
                        triangulateSlab(k.points, k.values, {}, BoundaryMode::Hull, full);
                        a.push_back(secondsSince(t0));
                        break;
                    }
                    case 1: {
                        flipped = k.previous; // in the pipeline the repair works on the kept mesh in place
                        const auto t0 = Clock::now();
                        repairSlabMesh(k.points, k.values, {}, BoundaryMode::Hull, flipped, &st);
                        b.push_back(secondsSince(t0));
                        break;
                    }
                    default: {
                        const auto t0 = Clock::now();
                        triangulateSlabInOrder(k.points, k.values, {}, BoundaryMode::Hull, k.order, ordered);
                        c.push_back(secondsSince(t0));
                    }
                    }
                }
            }
            tFull += median(a);
            tFlips += median(b);
            tOrdered += median(c);
            ++row.slabFrames;
            switch (st.outcome) {
            case SlabRepair::Flipped: ++row.repairedSlabs; break;
            case SlabRepair::FallbackInverted: ++row.inverted; break;
            case SlabRepair::FallbackHull: ++row.hull; break;
            default: ++row.unsupported; break;
            }
            row.flipCount += st.flips;
            row.invertedTriangles += st.invertedTriangles;
            row.reinserted += st.reinserted;
            if (st.outcome == SlabRepair::Flipped) {
                row.repairedFlips += median(b);
                row.repairedFull += median(a);
            }
            row.hullTriangles += st.hullTriangles;
            row.inCircle += st.inCircleTests;
            if (!isDelaunay(flipped) || !isDelaunay(ordered) || !flipped.isValid() || !ordered.isValid())
                ++row.notDelaunay;
            if (flipped.triangleCount() != full.triangleCount() || ordered.triangleCount() != full.triangleCount())
                ++row.countMismatch;
            row.differFlips += differingTriangles(full, flipped);
            row.differOrdered += differingTriangles(full, ordered);
            std::swap(k.previous, flipped);
        }
        row.full.push_back(tFull);
        row.flips.push_back(tFlips);
        row.ordered.push_back(tOrdered);
        if (o.perFrame)
            std::printf("  frame %2d (%5.1f deg): full %.2f ms, flips %.2f ms (%.2f), ordered %.2f ms (%.2f)\n", f,
                        degrees * f, 1e3 * tFull, 1e3 * tFlips, tFlips / tFull, 1e3 * tOrdered, tOrdered / tFull);
    }
    return row;
}

void printRow(const std::string& name, Projection projection, double degrees, const Row& r, const Options& o) {
    std::vector<double> rb, rc;
    for (std::size_t i = 0; i < r.full.size(); ++i) {
        rb.push_back(r.flips[i] / r.full[i]);
        rc.push_back(r.ordered[i] / r.full[i]);
    }
    const double sf = r.slabFrames ? double(r.slabFrames) : 1.0;
    std::printf("| %s | %s | %.1f | %zu | %zu | %.2f | %.2f | %.2f (%.2f-%.2f) | %.2f | %.2f (%.2f-%.2f) | %.1f%% | "
                "%.1f / %.1f / %.1f%% | %.1f / %.1f | %s | %.3f | %s | %zu / %zu |\n",
                name.c_str(), projection == Projection::Orthographic ? "ortho" : "persp", degrees, r.points, r.slabs,
                1e3 * median(r.full), 1e3 * median(r.flips), median(rb), *std::min_element(rb.begin(), rb.end()),
                *std::max_element(rb.begin(), rb.end()), 1e3 * median(r.ordered), median(rc),
                *std::min_element(rc.begin(), rc.end()), *std::max_element(rc.begin(), rc.end()),
                100.0 * double(r.repairedSlabs) / sf, 100.0 * double(r.inverted) / sf, 100.0 * double(r.hull) / sf,
                100.0 * double(r.unsupported) / sf, double(r.invertedTriangles) / sf, double(r.reinserted) / sf,
                r.repairedFull > 0.0 ? std::to_string(r.repairedFlips / r.repairedFull).substr(0, 4).c_str() : "-",
                double(r.flipCount) / (double(r.points) * o.frames),
                r.notDelaunay == 0 && r.countMismatch == 0 ? "yes" : "NO", r.differFlips, r.differOrdered);
    std::fflush(stdout);
}

void runAll(const std::string& name, const Volume& volume, const Options& o) {
    for (const Projection p : o.projections)
        for (const double a : o.angles)
            printRow(name, p, a, drag(volume, p, a, o), o);
}

// ---- --pipeline: FramePipeline's coherent frames ----

/// Keeps each frame until the next one is done, as the viewport does: the pipeline then writes fresh
/// storage (copy on write), and a repair copies the held mesh first.
class HoldingConsumer : public SlabConsumer {
  public:
    void beginFrame(const FrameInfo&) override { building.clear(); }
    void consumeSlab(const MeshedSlab& s) override { building.push_back(s); }
    void endFrame(bool) override { shown.swap(building); }
    std::vector<MeshedSlab> shown, building;
};

void pipelineDrag(const std::string& name, const std::shared_ptr<const Volume>& volume, Projection projection,
                  double degrees, const Options& o) {
    PipelineSettings on;
    on.threads = o.threads;
    on.coherentFrames = true;
    if (o.repairStep >= 0.0) on.repairMaxStepDegrees = o.repairStep;
    PipelineSettings off = on;
    off.coherentFrames = false;
    FramePipeline a, b;
    a.setSettings(on);
    b.setSettings(off);
    a.setVolume(volume);
    b.setVolume(volume);
    HoldingConsumer ha, hb;
    Camera camera = Camera::isometric(volume->bounds(), projection);
    a.render(camera, ha); // both start from a re-sliced frame (and warm their buffers)
    b.render(camera, hb);
    std::vector<double> ta, tb, ratio, ca, tr;
    std::size_t coherent = 0, repaired = 0, ordered = 0, fallback = 0, slabs = 0;
    for (int f = 0; f < o.frames; ++f) {
        camera = orbit(camera, degrees);
        // Interleaved, alternating which goes first.
        FrameStats sa, sb;
        if (f % 2 == 0) {
            sa = a.render(camera, ha);
            sb = b.render(camera, hb);
        } else {
            sb = b.render(camera, hb);
            sa = a.render(camera, ha);
        }
        ta.push_back(sa.totalSeconds);
        tb.push_back(sb.totalSeconds);
        ratio.push_back(sa.totalSeconds / sb.totalSeconds);
        if (sa.coherent) {
            ++coherent;
            ca.push_back(sa.totalSeconds);
            tr.push_back(sa.transformSeconds);
        }
        repaired += sa.repairedSlabs;
        ordered += sa.orderedSlabs;
        fallback += sa.fallbackSlabs;
        slabs += sa.coherent ? sa.repairedSlabs + sa.orderedSlabs + sa.fallbackSlabs : 0;
    }
    const double s = std::max<std::size_t>(1, slabs);
    const auto mean = [](const std::vector<double>& v) {
        double sum = 0.0;
        for (double x : v) sum += x;
        return v.empty() ? 0.0 : sum / double(v.size());
    };
    std::printf("| %s | %s | %zu | %.1f | %.1f | %.1f | **%.2f** | %.1f | %.1f | %.2f | %zu/%d | %.1f | **%.2f** | %.1f | "
                "%.0f%% / %.0f%% / %.0f%% |\n",
                name.c_str(), projection == Projection::Orthographic ? "ortho" : "persp", volume->pointCount(),
                degrees, 1e3 * mean(tb), 1e3 * mean(ta), mean(ta) / mean(tb), 1e3 * median(tb), 1e3 * median(ta),
                median(ratio), coherent, o.frames, ca.empty() ? 0.0 : 1e3 * median(ca),
                ca.empty() ? 0.0 : median(ca) / median(tb), tr.empty() ? 0.0 : 1e3 * median(tr), 100.0 * repaired / s,
                100.0 * ordered / s, 100.0 * fallback / s);
    std::fflush(stdout);
}

void accuracyRows(const std::string& name, const std::shared_ptr<const Volume>& volume, const Options& o) {
    const TransferFunction tf = bench::accuracyTransferFunction(*volume);
    const auto table = std::make_shared<const TransferTable>(tf);
    const TetMesh mesh = TetMesh::fromVolume(*volume, 0);
    CompositorSettings cs;
    cs.width = cs.height = 256;
    for (const char* viewName : {"iso", "+z"}) {
        const Camera target = std::string(viewName) == "iso"
                                  ? Camera::isometric(volume->bounds(), Projection::Perspective)
                                  : Camera::axisView(volume->bounds(), ViewAxis::PlusZ, Projection::Perspective);
        const ImageRgba reference = ReferenceRenderer::render(mesh, target, tf, cs);
        const auto rmse = [&](double degrees, bool coherent, bool vertical, bool* wasCoherent) {
            FramePipeline pipeline;
            PipelineSettings ps;
            ps.threads = o.threads;
            ps.coherentFrames = coherent;
            ps.coherentMaxDegrees = 90.0;
            pipeline.setSettings(ps);
            pipeline.setVolume(volume);
            pipeline.setTransferTable(table);
            if (coherent && degrees > 0.0) {
                // Slabs cut for a view `degrees` away (about the up or the right axis), then kept.
                Camera from = target;
                if (vertical) {
                    const glm::dvec3 right = glm::normalize(glm::cross(target.viewDirection(), target.up));
                    const glm::dmat3 r = glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(-degrees), right));
                    from.eye = target.centre + r * (target.eye - target.centre);
                    from.up = r * target.up;
                } else {
                    from = orbit(target, -degrees);
                }
                HoldingConsumer h;
                pipeline.render(from, h);
            }
            CpuCompositor cpu(cs);
            cpu.setTransferTable(table);
            FrameExportResult result;
            const ImageRgba image = renderFrame(pipeline, cpu, target, 256, 256, {}, {}, {}, &result);
            if (wasCoherent) *wasCoherent = result.firstTile.coherent;
            return compareImages(image, reference).rmse;
        };
        const double fresh = rmse(0.0, false, false, nullptr);
        std::printf("| %s | %s | %.4f |", name.c_str(), viewName, fresh);
        for (const double deg : o.accuracy) {
            if (deg == 0.0) continue;
            bool c1 = false, c2 = false;
            const double h = rmse(deg, true, false, &c1);
            const double v = rmse(deg, true, true, &c2);
            std::printf(" %.4f (%.2f) / %.4f (%.2f)%s |", h, h / fresh, v, v / fresh, c1 && c2 ? "" : " NOT COHERENT");
        }
        std::printf("\n");
        std::fflush(stdout);
    }
}

int runPipeline(const Options& o) {
    std::vector<std::pair<std::string, std::shared_ptr<const Volume>>> data;
    for (const std::size_t n : o.points) {
        DemoOptions d;
        d.scene = DemoScene::Halos;
        d.points = n;
        data.emplace_back("halos " + std::to_string(n / 1000) + "K", std::make_shared<const Volume>(generateDemoScene(d)));
    }
    const std::filesystem::path shared(SLABCAST_SHARED_DATA);
    if (o.bluntfin && std::filesystem::exists(shared / "bluntfin/bluntfinxyz.bin"))
        data.emplace_back("bluntfin", std::make_shared<const Volume>(readVolume(shared / "bluntfin/bluntfinxyz.bin")));
    if (o.frames > 0) {
        std::printf("FramePipeline drag about the up axis from the isometric view, %d frames, %d threads, default slicing "
                    "(target %d slabs), hull, holding consumer; coherent (coherentFrames, bound %.0f deg, repair "
                    "<= %.0f deg/frame) and re-sliced frames interleaved frame by frame\n\n",
                    o.frames, o.threads, kDefaultTargetSlabCount, PipelineSettings{}.coherentMaxDegrees,
                    PipelineSettings{}.repairMaxStepDegrees);
        std::printf("| data | proj | points | deg/frame | re-sliced ms (mean) | coherent setting ms (mean) | ratio of "
                    "means | re-sliced ms (median) | coherent setting ms (median) | median of per-frame ratios | "
                    "coherent frames | coherent frame ms (median) | coherent frame / re-sliced (medians) | gather ms "
                    "(median) | slabs repaired / ordered / fell back |\n"
                    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (const auto& [name, volume] : data)
            for (Projection p : o.projections)
                for (const double deg : o.angles) pipelineDrag(name, volume, p, deg, o);
    }
    if (!o.accuracy.empty()) {
        std::printf("\nRMSE against the exact reference, 256x256 perspective, default slicing, hull, ramp transfer "
                    "function, CPU compositor: a freshly sliced frame, and a coherent frame whose slabs were cut D "
                    "degrees away (drag about the up axis / the right axis), (ratio to fresh)\n\n| data | view | fresh |");
        for (const double deg : o.accuracy)
            if (deg > 0.0) std::printf(" %.0f deg |", deg);
        std::printf("\n|---|---|---|");
        for (const double deg : o.accuracy)
            if (deg > 0.0) std::printf("---|");
        std::printf("\n");
        if (o.bluntfin && std::filesystem::exists(shared / "bluntfin/bluntfin_tets.vtu"))
            accuracyRows("bluntfin_tets.vtu", std::make_shared<const Volume>(readVolume(shared / "bluntfin/bluntfin_tets.vtu")), o);
        DemoOptions d;
        d.scene = DemoScene::Halos;
        d.points = 50000;
        accuracyRows("halos 50K", std::make_shared<const Volume>(generateDemoScene(d)), o);
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--repeats") o.repeats = std::atoi(argv[i + 1]);
        else if (a == "--frames") o.frames = std::atoi(argv[i + 1]);
        else if (a == "--slabs") o.slabs = std::atoi(argv[i + 1]);
        else if (a == "--points") o.points = parseList(argv[i + 1]);
        else if (a == "--angles") o.angles = parseDoubles(argv[i + 1]);
        else if (a == "--bluntfin") o.bluntfin = std::atoi(argv[i + 1]) != 0;
        else if (a == "--per-frame") o.perFrame = std::atoi(argv[i + 1]) != 0;
        else if (a == "--pipeline") o.pipeline = std::atoi(argv[i + 1]) != 0;
        else if (a == "--threads") o.threads = std::atoi(argv[i + 1]);
        else if (a == "--repair-step") o.repairStep = std::atof(argv[i + 1]);
        else if (a == "--accuracy") o.accuracy = std::string(argv[i + 1]) == "none" ? std::vector<double>{} : parseDoubles(argv[i + 1]);
        else if (a == "--projections") {
            const std::string v = argv[i + 1];
            o.projections.clear();
            if (v.find("ortho") != std::string::npos) o.projections.push_back(Projection::Orthographic);
            if (v.find("persp") != std::string::npos) o.projections.push_back(Projection::Perspective);
        } else {
            std::fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (o.pipeline) return runPipeline(o);
    std::printf("drag about the up axis from the isometric view, slab assignment of frame 0 kept, target %d slabs, "
                "hull boundary, 1 thread, per slab median of %d interleaved repeats, times summed per frame\n\n",
                o.slabs, o.repeats);
    std::printf("| data | projection | deg/frame | points | slabs | full ms/frame | flips ms/frame | flips/full median "
                "(range over %d frames) | ordered ms/frame | ordered/full median (range) | slabs repaired by flips | "
                "fallback: inverted / hull / other | inverted triangles / vertices re-inserted, per slab and frame | "
                "flips/full on the repaired "
                "slabs | flips per point per frame | all Delaunay | triangles differing from full: flips / ordered |\n",
                o.frames);
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const std::size_t n : o.points) {
        DemoOptions d;
        d.scene = DemoScene::Halos;
        d.points = n;
        runAll("halos " + std::to_string(n / 1000) + "K", generateDemoScene(d), o);
    }
    if (o.bluntfin) {
        const std::filesystem::path blunt =
            std::filesystem::path(SLABCAST_SHARED_DATA) / "bluntfin/bluntfinxyz.bin";
        if (std::filesystem::exists(blunt))
            runAll("bluntfin", readVolume(blunt), o);
        else
            std::printf("(bluntfin skipped: %s not found)\n", blunt.c_str());
    }
    return 0;
}
