// SPDX-License-Identifier: BSD-3-Clause
// Issue 9, "sizing slabs by the transfer function": the count stop rule (the paper's, the default) against
// the weighted one (opacityWeights(): transparent points weigh nothing, points near opaque values more), at
// the default target of 25 slabs and at an equal number of slabs with points. RMSE against the exact
// reference (premultiplied RGBA, mean of the iso, +z and +x perspective views at 256x256, as bench-accuracy)
// and the frame time (transform, slicing, meshing, culling and CPU compositing, one thread, median of the
// repeats, the rules interleaved). FramePipeline cannot take weights, so this bench rebuilds its frame from
// the public building blocks — the same root slab, meshing and depth rule as its Deliverer — and checks first
// that with the count rule its image equals FramePipeline's.
// Run: build/tests/bench/tf_slabs_bench [--repeats 5] [--points 50000]
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "pipeline/frame_pipeline.h"
#include "pipeline/plane_box_polygon.h"
#include "pipeline/slab_mesher.h"
#include "pipeline/slab_slicer.h"
#include "pipeline/transform.h"
#include "reference/image_metrics.h"
#include "reference/reference_renderer.h"
#include "reference/tet_mesh.h"
#include "render/cpu_compositor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

using namespace slabcast;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct FrameCounts {
    std::size_t slabs = 0;
    std::size_t withPoints = 0;
    std::size_t delivered = 0;
    std::size_t triangles = 0;
};

// One frame as FramePipeline::buildMeshes() and its Deliverer make it (no clip box, serial), into `cpu`.
// `weights` null: the count rule.
FrameCounts renderSlabFrame(const Volume& volume, std::size_t field, const Camera& camera,
                            const TransferTable& table, const SlicingParameters& slicing,
                            const std::vector<float>* weights, BoundaryMode boundary, CpuCompositor& cpu) {
    FrameInfo info;
    info.camera = camera;
    info.view = camera.viewMatrix();
    info.origin = glm::dvec3(info.view * glm::dvec4(volume.origin, 1.0));
    info.bounds = volume.bounds();
    info.depth = camera.nearFar(volume.bounds());

    thread_local ViewPoints points;
    transformToView(volume, volume.fields[field], camera, points);
    const Bounds box = volume.bounds();
    std::array<glm::dvec3, 8> corners{};
    double zLo = std::numeric_limits<double>::infinity(), zHi = -zLo;
    const bool hasBox = !box.isEmpty();
    if (hasBox) {
        const glm::dmat3 rotation(info.view);
        const std::array<glm::dvec3, 8> c = boxCorners(box.min, box.max);
        for (std::size_t i = 0; i < 8; ++i) {
            corners[i] = rotation * (c[i] - volume.origin);
            zLo = std::min(zLo, corners[i].z);
            zHi = std::max(zHi, corners[i].z);
        }
    }
    if (camera.projection == Projection::Perspective) {
        const double limit = -info.depth.nearDistance - info.origin.z;
        zHi = std::min(zHi, limit);
        std::size_t kept = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            if (!(double(points.z[i]) <= limit)) continue;
            points.x[kept] = points.x[i];
            points.y[kept] = points.y[i];
            points.z[kept] = points.z[i];
            points.index[kept] = points.index[i];
            points.value[kept] = points.value[i];
            ++kept;
        }
        points.resize(kept);
    }
    for (float z : points.z) {
        zLo = std::min(zLo, double(z));
        zHi = std::max(zHi, double(z));
    }
    FrameCounts counts;
    cpu.beginFrame(info);
    if (points.empty()) {
        cpu.endFrame(true);
        return counts;
    }
    const std::vector<Slab> slabs =
        weights ? sliceSlabs(points, slicing, zLo, zHi, *weights) : sliceSlabs(points, slicing, zLo, zHi);
    counts.slabs = slabs.size();

    // Mesh, cull and deliver in order; the depth rule of FramePipeline's Deliverer: each slab with points
    // spans to the middle of the gaps to its neighbours with points (and to the root's ends).
    thread_local std::vector<glm::vec2> projected, polygon;
    thread_local std::vector<std::int32_t> runs;
    SlabMesh held, next;
    const Slab* heldSlab = nullptr;
    std::size_t heldVisible = 0;
    double heldPlane = 0.0, heldFar = zLo;
    const auto emit = [&](double zFar, double zNear) {
        if (heldVisible == 0) return;
        MeshedSlab m;
        m.order = counts.delivered;
        m.zFar = zFar;
        m.zNear = zNear;
        m.planeZ = heldPlane;
        m.thickness = zNear - zFar;
        m.positions = held.positions;
        m.values = held.values;
        m.triangles = std::span(held.triangles).first(heldVisible);
        cpu.consumeSlab(m);
        ++counts.delivered;
        counts.triangles += heldVisible / 3;
    };
    for (const Slab& slab : slabs) {
        if (slab.empty()) continue;
        ++counts.withPoints;
        const double planeZ = 0.5 * (slab.zFar + slab.zNear);
        const std::size_t n = slab.size();
        projected.resize(n);
        const float* x = points.x.data() + slab.begin;
        const float* y = points.y.data() + slab.begin;
        const float* z = points.z.data() + slab.begin;
        if (camera.projection == Projection::Orthographic) {
            for (std::size_t i = 0; i < n; ++i)
                projected[i] = {x[i], y[i]};
        } else {
            const glm::dvec3 o = info.origin;
            const double plane = o.z + planeZ;
            for (std::size_t i = 0; i < n; ++i) {
                const double s = plane / (o.z + double(z[i]));
                projected[i] = {float((o.x + double(x[i])) * s - o.x), float((o.y + double(y[i])) * s - o.y)};
            }
        }
        polygon.clear();
        if (boundary != BoundaryMode::Hull && hasBox)
            for (const glm::dvec2& p : planeBoxPolygon(corners, planeZ))
                polygon.emplace_back(p);
        triangulateSlab(projected, std::span<const float>(points.value.data() + slab.begin, n), polygon, boundary,
                        next);
        // Culling as FramePipeline::cullSlab: visible triangles first, in their order.
        runs.resize(next.values.size());
        for (std::size_t i = 0; i < next.values.size(); ++i)
            runs[i] = table.zeroRun(next.values[i]);
        std::vector<std::uint32_t>& tris = next.triangles;
        std::size_t kept = 0;
        for (std::size_t t = 0; t < tris.size(); t += 3) {
            if (TransferTable::sameZeroRun(runs[tris[t]], runs[tris[t + 1]], runs[tris[t + 2]])) continue;
            if (kept != t) {
                std::swap(tris[kept], tris[t]);
                std::swap(tris[kept + 1], tris[t + 1]);
                std::swap(tris[kept + 2], tris[t + 2]);
            }
            kept += 3;
        }
        if (heldSlab) {
            const double boundaryZ = 0.5 * (heldSlab->zNear + slab.zFar);
            emit(heldFar, boundaryZ);
            heldFar = boundaryZ;
        }
        std::swap(held, next);
        heldSlab = &slab;
        heldVisible = kept;
        heldPlane = planeZ;
    }
    if (heldSlab) emit(heldFar, zHi);
    cpu.endFrame(true);
    return counts;
}

// The CLI's default transfer function (makeTransferFunction): cool-warm colours, opacity 0 -> 1 over the
// range, a log scale for wide positive ranges, unit distance diagonal / 10.
TransferFunction defaultTf(const Field& field, const Bounds& bounds) {
    const FieldStats& st = field.stats;
    TransferFunction tf;
    tf.name = "default";
    tf.colors = {{0.0, {0.230, 0.299, 0.754}}, {0.5, {0.865, 0.865, 0.865}}, {1.0, {0.706, 0.016, 0.150}}};
    tf.opacities = {{0.0, 0.0}, {1.0, 1.0}};
    tf.rangeMin = st.min;
    tf.rangeMax = st.max;
    if (st.minPositive > 0.0 && st.max > 1000.0 * st.minPositive) {
        tf.scale = ScalarScale::Log;
        tf.rangeMin = st.minPositive;
    }
    tf.unitDistance = bounds.diagonal() / 10.0;
    tf.validate();
    return tf;
}

// Transparent but for a narrow band (a tent of half-width 0.03 in t, peak opacity 1 per diagonal / 40)
// around the normalized value of the field's `quantile`: an isosurface-like shell.
TransferFunction bandTf(const Field& field, const Bounds& bounds, double quantile) {
    TransferFunction tf = defaultTf(field, bounds);
    tf.name = "band";
    std::vector<float> v;
    for (float x : field.values)
        if (std::isfinite(x)) v.push_back(x);
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(quantile * double(v.size() - 1)), v.end());
    const double c = std::clamp(tf.normalize(v[std::size_t(quantile * double(v.size() - 1))]), 0.05, 0.95);
    tf.opacities = {{0.0, 0.0}, {c - 0.03, 0.0}, {c, 1.0}, {c + 0.03, 0.0}, {1.0, 0.0}};
    tf.unitDistance = bounds.diagonal() / 40.0;
    tf.validate();
    return tf;
}

struct Rule {
    std::string name;
    bool weighted = false;
    OpacityWeighting weighting;
    bool matchCount = false; ///< target chosen per view so that the slabs with points match the count rule's
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// Slabs with points of one slicing (no meshing).
std::size_t slabsWithPoints(const Volume& volume, std::size_t field, const Camera& camera, int target,
                            const std::vector<float>* weights) {
    // The root slab exactly as renderSlabFrame (and FramePipeline) make it, so that the tree is the same.
    ViewPoints p;
    transformToView(volume, volume.fields[field], camera, p);
    const glm::dmat4 view = camera.viewMatrix();
    const glm::dvec3 origin = glm::dvec3(view * glm::dvec4(volume.origin, 1.0));
    const Bounds box = volume.bounds();
    double zLo = std::numeric_limits<double>::infinity(), zHi = -zLo;
    const glm::dmat3 rotation(view);
    for (const glm::dvec3& c : boxCorners(box.min, box.max)) {
        const double z = (rotation * (c - volume.origin)).z;
        zLo = std::min(zLo, z);
        zHi = std::max(zHi, z);
    }
    if (camera.projection == Projection::Perspective) {
        const double limit = -camera.nearFar(box).nearDistance - origin.z;
        zHi = std::min(zHi, limit);
        std::size_t kept = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (!(double(p.z[i]) <= limit)) continue;
            p.x[kept] = p.x[i];
            p.y[kept] = p.y[i];
            p.z[kept] = p.z[i];
            p.index[kept] = p.index[i];
            p.value[kept] = p.value[i];
            ++kept;
        }
        p.resize(kept);
    }
    for (float z : p.z) {
        zLo = std::min(zLo, double(z));
        zHi = std::max(zHi, double(z));
    }
    SlicingParameters s = defaultSlicing();
    s.targetSlabCount = target;
    const std::vector<Slab> slabs = weights ? sliceSlabs(p, s, zLo, zHi, *weights) : sliceSlabs(p, s, zLo, zHi);
    return std::size_t(std::count_if(slabs.begin(), slabs.end(), [](const Slab& x) { return !x.empty(); }));
}

int matchedTarget(const Volume& volume, std::size_t field, const Camera& camera, std::size_t wanted,
                  const std::vector<float>& weights) {
    int best = kDefaultTargetSlabCount;
    std::size_t bestDiff = std::numeric_limits<std::size_t>::max();
    for (int t = 2; t <= 400; t += (t < 60 ? 1 : 5)) {
        const std::size_t n = slabsWithPoints(volume, field, camera, t, &weights);
        const std::size_t diff = n > wanted ? n - wanted : wanted - n;
        if (diff < bestDiff) {
            bestDiff = diff;
            best = t;
        }
        if (n > 2 * wanted) break;
    }
    return best;
}

struct Data {
    std::string name;
    std::shared_ptr<const Volume> volume;
    double bandQuantile = 0.75;
};

void runData(const Data& data, int repeats) {
    const Volume& volume = *data.volume;
    const std::size_t field = 0;
    const TetMesh mesh = TetMesh::fromVolume(volume, field);
    CompositorSettings cs;
    cs.width = cs.height = 256;
    cs.threads = 1;
    const std::vector<std::pair<std::string, Camera>> views = {
        {"iso", Camera::isometric(volume.bounds(), Projection::Perspective)},
        {"+z", Camera::axisView(volume.bounds(), ViewAxis::PlusZ, Projection::Perspective)},
        {"+x", Camera::axisView(volume.bounds(), ViewAxis::PlusX, Projection::Perspective)}};
    const std::vector<Rule> rules = {
        {"count (default)", false, {}, false},
        {"weighted", true, {}, false},
        {"weighted, equal slabs", true, {}, true},
        {"weighted floor 0.2, equal slabs", true, {0.2, 1.0 / 64.0}, true},
    };
    for (const TransferFunction& tf :
         {defaultTf(volume.fields[field], volume.bounds()), bandTf(volume.fields[field], volume.bounds(), data.bandQuantile)}) {
        const auto table = std::make_shared<const TransferTable>(tf);
        std::vector<std::vector<float>> weights(rules.size());
        std::vector<double> weightSeconds(rules.size(), 0.0);
        for (std::size_t r = 0; r < rules.size(); ++r) {
            if (!rules[r].weighted) continue;
            const auto t0 = Clock::now();
            weights[r] = opacityWeights(volume.fields[field].values, *table, rules[r].weighting);
            weightSeconds[r] = secondsSince(t0);
        }
        struct Acc {
            double rmse = 0.0;
            FrameCounts counts;
            std::vector<double> seconds;
            std::string targets;
        };
        std::vector<Acc> acc(rules.size());
        double refRms = 0.0, checkMax = 0.0;
        for (const auto& [viewName, camera] : views) {
            const ImageRgba reference = ReferenceRenderer::render(mesh, camera, tf, cs);
            const ImageRgba black(cs.width, cs.height);
            refRms += compareImages(reference, black).rmse;
            // Per-view slicing targets: the count rule's 25, or a target matching its slabs with points.
            const std::size_t countSlabs = slabsWithPoints(volume, field, camera, kDefaultTargetSlabCount, nullptr);
            std::vector<int> targets(rules.size(), kDefaultTargetSlabCount);
            for (std::size_t r = 0; r < rules.size(); ++r)
                if (rules[r].matchCount) targets[r] = matchedTarget(volume, field, camera, countSlabs, weights[r]);
            CpuCompositor cpu(cs);
            cpu.setTransferTable(table);
            // Fair comparison: the count rule through this bench equals FramePipeline's frame.
            {
                FramePipeline pipeline;
                PipelineSettings ps;
                ps.threads = 1;
                pipeline.setSettings(ps);
                pipeline.setVolume(data.volume, field);
                pipeline.setTransferTable(table);
                pipeline.render(camera, cpu);
                const ImageRgba viaPipeline = cpu.image();
                renderSlabFrame(volume, field, camera, *table, defaultSlicing(), nullptr, BoundaryMode::Hull, cpu);
                checkMax = std::max(checkMax, compareImages(viaPipeline, cpu.image()).maxError);
            }
            std::vector<std::vector<double>> times(rules.size());
            for (int rep = 0; rep < repeats; ++rep) {
                for (std::size_t r = 0; r < rules.size(); ++r) { // interleaved
                    SlicingParameters s = defaultSlicing();
                    s.targetSlabCount = targets[r];
                    const auto t0 = Clock::now();
                    const FrameCounts c = renderSlabFrame(volume, field, camera, *table, s,
                                                          rules[r].weighted ? &weights[r] : nullptr,
                                                          BoundaryMode::Hull, cpu);
                    times[r].push_back(secondsSince(t0));
                    if (rep == 0) {
                        acc[r].rmse += compareImages(cpu.image(), reference).rmse / double(views.size());
                        acc[r].counts.slabs += c.slabs;
                        acc[r].counts.withPoints += c.withPoints;
                        acc[r].counts.delivered += c.delivered;
                        acc[r].counts.triangles += c.triangles;
                        acc[r].targets += (acc[r].targets.empty() ? "" : "/") + std::to_string(targets[r]);
                    }
                }
            }
            for (std::size_t r = 0; r < rules.size(); ++r)
                acc[r].seconds.push_back(median(times[r]));
        }
        std::printf("check %s / %s: count rule via this bench vs FramePipeline, max channel difference %.3g\n",
                    data.name.c_str(), tf.name.c_str(), checkMax);
        const double baseRmse = acc[0].rmse;
        double baseMs = 0.0;
        for (double s : acc[0].seconds)
            baseMs += 1e3 * s / double(views.size());
        for (std::size_t r = 0; r < rules.size(); ++r) {
            double ms = 0.0;
            for (double s : acc[r].seconds)
                ms += 1e3 * s / double(views.size());
            const double nv = double(views.size());
            std::printf("| %s | %s | %s | %s | %.1f | %.1f | %.1f | %.0f | %.2f | %.2f | %.5f | %.3f | %.2f | %.2f |\n",
                        data.name.c_str(), tf.name.c_str(), rules[r].name.c_str(), acc[r].targets.c_str(),
                        double(acc[r].counts.slabs) / nv, double(acc[r].counts.withPoints) / nv,
                        double(acc[r].counts.delivered) / nv, double(acc[r].counts.triangles) / nv, ms,
                        1e3 * weightSeconds[r], acc[r].rmse, acc[r].rmse / (refRms / nv), acc[r].rmse / baseRmse,
                        ms / baseMs);
            std::fflush(stdout);
        }
    }
}

} // namespace

int main(int argc, char** argv) {
    int repeats = 5;
    std::size_t demoPoints = 50000;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--repeats")) repeats = std::max(1, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--points")) demoPoints = std::size_t(std::max(100, std::atoi(argv[i + 1])));
    }
    std::printf("tf_slabs_bench: count vs weighted stop rule; 256x256, perspective, views iso/+z/+x (mean), hull, "
                "per-fragment, CPU compositor and pipeline on 1 thread, median of %d, interleaved\n\n"
                "| data | TF | rule | targets (iso/+z/+x) | slabs | with points | delivered | triangles | frame ms "
                "| weights ms | RMSE | RMSE / ref RMS | RMSE ratio | time ratio |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                repeats);
    std::vector<Data> sets;
    const std::filesystem::path shared(SLABCAST_SHARED_DATA);
    if (std::filesystem::exists(shared / "bluntfin/bluntfin_tets.vtu"))
        sets.push_back({"bluntfin", std::make_shared<const Volume>(readVolume(shared / "bluntfin/bluntfin_tets.vtu")), 0.75});
    else
        std::printf("(bluntfin skipped: %s not found)\n", (shared / "bluntfin/bluntfin_tets.vtu").c_str());
    DemoOptions d;
    d.points = demoPoints;
    sets.push_back({"halos " + std::to_string(demoPoints / 1000) + "K", std::make_shared<const Volume>(generateDemoScene(d)), 0.5});
    d.scene = DemoScene::MarschnerLobb;
    sets.push_back({"marschner-lobb " + std::to_string(demoPoints / 1000) + "K",
                    std::make_shared<const Volume>(generateDemoScene(d)), 0.5});
    for (const Data& data : sets)
        runData(data, repeats);
    return 0;
}
