// SPDX-License-Identifier: BSD-3-Clause
// The slab pipeline, stage by stage, against raw CGAL insertion of the same points, serial against
// parallel, and re-used meshes after a transfer-function edit: every figure of a row measured side by side,
// interleaved, median of --repeats runs, so that the ratios survive a noisy machine.
//
// Run: build/tests/bench/pipeline_bench [--repeats 5] [--points 10000,100000,1000000,3000000] [--threads 2]
//                                       [--slabs 100]
// Prints a Markdown table (the README's).
#include "bench_support.h"
#include "demo/demo_scenes.h"
#include "io/volume_reader.h"
#include "pipeline/frame_pipeline.h"
#include "pipeline/slab_mesher.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace slabcast;

namespace {

using namespace slabcast::bench;



class CountingConsumer : public SlabConsumer {
  public:
    void beginFrame(const FrameInfo&) override { triangles = 0; }
    void consumeSlab(const MeshedSlab& s) override { triangles += s.triangles.size() / 3; }
    void endFrame(bool) override {}
    std::size_t triangles = 0;
};

/// Keeps each frame until the next one is done, as the viewport does (it composites frame N while N+1 is
/// meshed): the pipeline then meshes into fresh storage (copy on write) instead of re-using its own.
class HoldingConsumer : public SlabConsumer {
  public:
    void beginFrame(const FrameInfo&) override { building.clear(); }
    void consumeSlab(const MeshedSlab& s) override { building.push_back(s); }
    void endFrame(bool) override { shown.swap(building); }
    std::vector<MeshedSlab> shown, building;
};

struct Options {
    int repeats = 5;
    int threads = 2;
    int slabs = 100;
    std::vector<std::size_t> points{10'000, 100'000, 1'000'000, 3'000'000};
    std::string plot; ///< --plot FILE.svg: the cost-growth plot of the halos rows
};

// Raw single-threaded CGAL insertion of every slab's points as the pipeline projected them
// (orthographic: x, y), the yardstick for the meshing stage.
// With `threads` > 1, the slabs are dealt to that many plain threads: the speed-up this machine gives
// CGAL insertion itself, the ceiling for the pipeline's.
double rawCgalSeconds(const FramePipeline& pipeline, int threads = 1) {
    const ViewPoints& p = pipeline.viewPoints();
    const std::vector<Slab> slabs = pipeline.slabs();
    const auto work = [&](int self) {
        std::vector<glm::vec2> xy;
        std::size_t faces = 0;
        for (std::size_t k = std::size_t(self); k < slabs.size(); k += std::size_t(threads)) {
            const Slab& s = slabs[k];
            xy.resize(s.size());
            for (std::size_t i = 0; i < s.size(); ++i)
                xy[i] = {p.x[s.begin + i], p.y[s.begin + i]};
            faces += rawDelaunayFaceCount(xy);
        }
        if (faces == 0 && !slabs.empty()) std::fprintf(stderr, "no faces?\n");
    };
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
        pool.emplace_back(work, t);
    work(0);
    for (std::thread& t : pool)
        t.join();
    return secondsSince(t0);
}

/// The idea of a sorted-input path (points arriving in the previous frame's order): how much of raw CGAL
/// insertion its spatial sort is, i.e. the most that skipping the sort could save. Summed over the slabs.
RawDelaunayParts sortedInputParts(const FramePipeline& pipeline) {
    const ViewPoints& p = pipeline.viewPoints();
    RawDelaunayParts sum;
    std::vector<glm::vec2> xy;
    for (const Slab& s : pipeline.slabs()) {
        xy.resize(s.size());
        for (std::size_t i = 0; i < s.size(); ++i) xy[i] = {p.x[s.begin + i], p.y[s.begin + i]};
        const RawDelaunayParts parts = rawDelaunayParts(xy);
        sum.sortSeconds += parts.sortSeconds;
        sum.insertSeconds += parts.insertSeconds;
        sum.faces += parts.faces;
    }
    return sum;
}
std::vector<std::string> sortedInputRows;
std::vector<std::string> heldRows;

/// Per point of one row, for the cost-growth plot (microseconds).
struct Cost {
    double points = 0.0;
    double serial = 0.0;   ///< 1-thread frame
    double perCore = 0.0;  ///< N-thread frame x N: the core time a point costs
    double raw = 0.0;      ///< raw single-threaded CGAL insertion
};

/// A self-contained SVG: time per point (linear y from 0) against points (log x), one polyline per series.
std::string costGrowthSvg(const std::vector<Cost>& rows, int threads) {
    const double w = 760, h = 480, left = 70, right = 200, top = 40, bottom = 60;
    double lo = 1e300, hi = 0.0, ymax = 0.0;
    for (const Cost& c : rows) {
        lo = std::min(lo, c.points);
        hi = std::max(hi, c.points);
        ymax = std::max({ymax, c.serial, c.perCore, c.raw});
    }
    const double d0 = std::floor(std::log10(lo)), d1 = std::ceil(std::log10(hi));
    ymax = std::ceil(ymax * 5.0) / 5.0 + 0.2;
    const auto X = [&](double n) { return left + (std::log10(n) - d0) / std::max(1.0, d1 - d0) * (w - left - right); };
    const auto Y = [&](double us) { return h - bottom - us / ymax * (h - top - bottom); };
    std::ostringstream svg;
    svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w
        << "\" height=\"" << h << "\" font-family=\"sans-serif\" font-size=\"13\">\n"
        << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        << "<text x=\"" << left << "\" y=\"24\" font-size=\"16\">Cost growth: time per point of a new view "
           "(halos, pipeline_bench)</text>\n";
    for (double d = d0; d <= d1; d += 1.0) {
        svg << "<line x1=\"" << X(std::pow(10.0, d)) << "\" y1=\"" << top << "\" x2=\"" << X(std::pow(10.0, d)) << "\" y2=\""
            << h - bottom << "\" stroke=\"#ddd\"/>\n<text x=\"" << X(std::pow(10.0, d)) << "\" y=\"" << h - bottom + 18
            << "\" text-anchor=\"middle\">1e" << int(d) << "</text>\n";
    }
    for (double y = 0.0; y <= ymax + 1e-9; y += 0.2) {
        svg << "<line x1=\"" << left << "\" y1=\"" << Y(y) << "\" x2=\"" << w - right << "\" y2=\"" << Y(y)
            << "\" stroke=\"#ddd\"/>\n<text x=\"" << left - 8 << "\" y=\"" << Y(y) + 4 << "\" text-anchor=\"end\">" << y
            << "</text>\n";
    }
    svg << "<text x=\"" << (left + w - right) / 2 << "\" y=\"" << h - 18 << "\" text-anchor=\"middle\">points (log scale)"
        << "</text>\n<text transform=\"translate(20," << (top + h - bottom) / 2
        << ") rotate(-90)\" text-anchor=\"middle\">microseconds per point</text>\n";
    struct Series {
        const char* name;
        const char* colour;
        double Cost::*value;
    };
    const std::string perCoreName = "frame, " + std::to_string(threads) + " threads x " + std::to_string(threads);
    const Series series[] = {{"frame, 1 thread", "#1f77b4", &Cost::serial},
                             {perCoreName.c_str(), "#d62728", &Cost::perCore},
                             {"raw CGAL insertion", "#2ca02c", &Cost::raw}};
    int k = 0;
    for (const Series& se : series) {
        svg << "<polyline class=\"series\" fill=\"none\" stroke=\"" << se.colour << "\" stroke-width=\"2\" points=\"";
        for (const Cost& c : rows) svg << X(c.points) << "," << Y(c.*se.value) << " ";
        svg << "\"/>\n";
        for (const Cost& c : rows)
            svg << "<circle cx=\"" << X(c.points) << "\" cy=\"" << Y(c.*se.value) << "\" r=\"3.5\" fill=\"" << se.colour
                << "\"><title>" << c.points << " points: " << c.*se.value << " us</title></circle>\n";
        const double ly = top + 20 + 22 * k++;
        svg << "<line x1=\"" << w - right + 12 << "\" y1=\"" << ly << "\" x2=\"" << w - right + 36 << "\" y2=\"" << ly
            << "\" stroke=\"" << se.colour << "\" stroke-width=\"2\"/><text x=\"" << w - right + 42 << "\" y=\"" << ly + 4
            << "\">" << se.name << "</text>\n";
    }
    svg << "</svg>\n";
    return svg.str();
}

Cost row(const std::string& name, const std::shared_ptr<const Volume>& volume, const Options& o) {
    PipelineSettings base;
    base.slicing.targetSlabCount = o.slabs;
    base.boundary = BoundaryMode::Hull;
    const FieldStats& st = volume->fields[0].stats;
    TransferFunction tf = TransferFunction::ramp(st.min, st.max, 0.8);
    tf.opacities = {{0.0, 0.0}, {0.3, 0.0}, {0.7, 0.8}, {1.0, 0.8}};
    const auto table = std::make_shared<const TransferTable>(tf);
    TransferFunction tf2 = tf;
    tf2.opacities = {{0.0, 0.0}, {0.2, 0.0}, {0.6, 0.8}, {1.0, 0.8}};
    const auto table2 = std::make_shared<const TransferTable>(tf2);

    FramePipeline serial, parallel, holding;
    PipelineSettings s1 = base, s2 = base;
    s1.threads = 1;
    s2.threads = o.threads;
    serial.setSettings(s1);
    parallel.setSettings(s2);
    holding.setSettings(s2);
    serial.setVolume(volume);
    parallel.setVolume(volume);
    holding.setVolume(volume);
    serial.setTransferTable(table);
    parallel.setTransferTable(table);
    holding.setTransferTable(table);
    HoldingConsumer holder;
    const Camera camera = Camera::isometric(volume->bounds(), Projection::Orthographic);

    std::vector<double> transform, slice, mesh, cull, frame1, frame2, raw, rawParallel, reused, recolour, sortS, insertS,
        held;
    FrameStats last;
    CountingConsumer consumer;
    for (int r = 0; r < o.repeats; ++r) {
        serial.invalidate();
        parallel.invalidate();
        last = serial.render(camera, consumer);
        transform.push_back(last.transformSeconds);
        slice.push_back(last.sliceSeconds);
        mesh.push_back(last.meshSeconds);
        cull.push_back(last.cullSeconds);
        frame1.push_back(last.totalSeconds);
        raw.push_back(rawCgalSeconds(serial));
        rawParallel.push_back(rawCgalSeconds(serial, o.threads));
        const RawDelaunayParts parts = sortedInputParts(serial);
        sortS.push_back(parts.sortSeconds);
        insertS.push_back(parts.insertSeconds);
        // Alternating which of the two goes first, so that neither always follows the serial and raw runs.
        const auto plainFrame = [&] { frame2.push_back(parallel.render(camera, consumer).totalSeconds); };
        const auto heldFrame = [&] {
            holding.invalidate();
            held.push_back(holding.render(camera, holder).totalSeconds);
        };
        if (r % 2 == 0) {
            plainFrame();
            heldFrame();
        } else {
            heldFrame();
            plainFrame();
        }
        // An opacity edit (re-cull, no re-mesh), then a colour-only edit (nothing but delivery).
        parallel.setTransferTable(r % 2 ? table : table2);
        const FrameStats edited = parallel.render(camera, consumer);
        if (!edited.reusedMeshes) std::fprintf(stderr, "meshes were not reused\n");
        reused.push_back(edited.totalSeconds);
        recolour.push_back(parallel.render(camera, consumer).totalSeconds);
    }
    const double n = double(last.points);
    const double meshS = median(mesh), rawS = median(raw), f1 = median(frame1), f2 = median(frame2);
    std::printf("| %s | %zu | %zu | %zu | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | %.1f | %.1f | %.2f | %.2f | %.2f | %.1f "
                "| %.2f | %.0f |\n",
                name.c_str(), last.points, last.slabs, last.triangles + last.culledTriangles,
                1e3 * median(transform), 1e3 * median(slice), 1e3 * median(cull), 1e3 * meshS, 1e3 * rawS, rawS / meshS, 1e3 * f1,
                1e3 * f2, f1 / f2, rawS / median(rawParallel), rawS / (f2 * o.threads), n / f2 / 1e6,
                1e3 * median(reused), 1.0 / std::max(1e-9, median(recolour)));
    std::fflush(stdout);
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %.1f | %.1f | %.1f | %.1f%% |", name.c_str(), 1e3 * rawS,
                  1e3 * median(sortS), 1e3 * median(insertS), 100.0 * median(sortS) / rawS);
    sortedInputRows.push_back(line);
    std::snprintf(line, sizeof line, "| %s | %.1f | %.1f | %.3f |", name.c_str(), 1e3 * f2, 1e3 * median(held),
                  median(held) / f2);
    heldRows.push_back(line);
    return {n, 1e6 * f1 / n, 1e6 * f2 * o.threads / n, 1e6 * rawS / n};
}


} // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--repeats") o.repeats = std::atoi(argv[i + 1]);
        else if (a == "--threads") o.threads = std::atoi(argv[i + 1]);
        else if (a == "--slabs") o.slabs = std::atoi(argv[i + 1]);
        else if (a == "--points") o.points = parseList(argv[i + 1]);
        else if (a == "--plot") o.plot = argv[i + 1];
        else {
            std::fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    std::printf("target %d slabs, hull boundary, orthographic isometric view, %d threads vs 1, median of %d\n\n",
                o.slabs, o.threads, o.repeats);
    std::printf("| data | points | slabs | triangles | transform ms | slice ms | cull ms | mesh ms (1 thread) | raw CGAL ms "
                "| raw/mesh | frame ms, 1 thread | frame ms, %d threads | speed-up | raw CGAL speed-up | "
                "throughput per core vs raw | Mpoints/s | opacity edit ms | colour edit fps |\n",
                o.threads);
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::vector<Cost> costs;
    for (std::size_t n : o.points) {
        DemoOptions d;
        d.scene = DemoScene::Halos;
        d.points = n;
        costs.push_back(row("halos " + std::to_string(n / 1000) + "K", std::make_shared<const Volume>(generateDemoScene(d)), o));
    }
    if (!o.plot.empty()) {
        std::ofstream(o.plot) << costGrowthSvg(costs, o.threads);
        std::printf("(cost-growth plot written to %s)\n", o.plot.c_str());
    }
    const std::filesystem::path blunt = std::filesystem::path(SLABCAST_SHARED_DATA) / "bluntfin/bluntfinxyz.bin";
    if (std::filesystem::exists(blunt))
        row("bluntfin", std::make_shared<const Volume>(readVolume(blunt)), o);
    else
        std::printf("(bluntfin skipped: %s not found)\n", blunt.c_str());
    std::printf("\nA sorted-input path (points in the previous frame's order, no sort): the spatial sort's share of "
                "raw CGAL insertion, the most it could save\n\n| data | raw CGAL ms | spatial sort ms | insertion of "
                "sorted points ms | sort share |\n|---|---|---|---|---|\n");
    for (const std::string& line : sortedInputRows) std::printf("%s\n", line.c_str());
    std::printf("\nA consumer that keeps each frame until the next is done (the viewport): the pipeline meshes into "
                "fresh storage instead of its own (copy on write)\n\n| data | frame ms, 2 threads | frame ms, frame "
                "held | held / plain |\n|---|---|---|---|\n");
    for (const std::string& line : heldRows) std::printf("%s\n", line.c_str());
    return 0;
}
