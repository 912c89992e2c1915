// SPDX-License-Identifier: BSD-3-Clause
// Soak: thousands of frames along a scripted camera path (rotation, zoom, pan) over the halos demo scene,
// with transfer-function edits in between, through the real FramePipeline and CpuCompositor. Samples the
// resident memory (VmRSS) and the time of every frame, prints a table per block of frames and, at the end,
// the memory growth after the warm-up and the frame-time stability. Exits 1 when the resident memory grew
// by more than --max-growth percent after the warm-up.
//
// The frames are what the workbench draws while the user navigates: its Auto rule (chooseAutoLevel,
// core/model/level_choice.h) picks the finest level of
// the hierarchy whose last measured meshing time fits the 33 ms budget; after every --stop-every moving
// frames the user stops and, as in the workbench, the view refines one level per frame down to the finest.
// On a shared machine Auto's pick flips with the load, and the memory with the mix of levels, which would
// hide what the soak is after: by default the moving level is Auto's most frequent pick over the moving
// frames between the first and the second stop, fixed from then on (--moving-level dynamic keeps Auto
// going; --moving-level N draws level N).
//
// Run: build/tests/bench/soak_bench [--frames 10000] [--points 1000000] [--size 384x384] [--block 1000]
//        [--warmup 1000] [--edit-every 50] [--stop-every 100] [--budget-ms 33] [--max-growth 5]
//        [--moving-level auto|dynamic|N] [--cache PATH.slabh | --no-cache] [--no-rss-check] [--trace-memory]
// The hierarchy of the scene is built once and cached in a .slabh beside the executable (--cache).
#include "bench_support.h"
#include "data/error.h"
#include "data/memory_budget.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "model/level_choice.h"
#include "pipeline/frame_pipeline.h"
#include "render/cpu_compositor.h"

#include <glm/geometric.hpp>

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace slabcast;

namespace {

using namespace slabcast::bench;

constexpr double kPi = 3.14159265358979323846;

struct Options {
    int frames = 10'000;
    std::size_t points = 1'000'000;
    int width = 384, height = 384;
    int block = 1000;
    int warmup = 1000;
    int editEvery = 50;
    int stopEvery = 100;
    double budgetSeconds = 0.033; // the workbench's default Auto budget (LevelDock)
    double maxGrowthPercent = 5.0;
    bool rssCheck = true;
    bool traceMemory = false; // print every frame that changed the heap in use
    /// The level moving frames draw: -1 = Auto's pick, frozen after the first two stops (the default),
    /// -2 = Auto's pick at every frame, as the workbench (the workload then follows the machine's load),
    /// or a fixed level.
    int movingLevel = -1;
    std::filesystem::path cache; // empty: no cache
};

std::size_t residentBytes() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmRSS:", 0) == 0) return std::stoul(line.substr(6)) * 1024;
    return 0;
}

// Bytes malloc has handed out and not had back (glibc, all arenas): when this stays flat while the resident
// memory grows, the growth is the allocator keeping freed memory, not a leak.
std::size_t heapInUse() {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
    const struct mallinfo2 m = mallinfo2();
    return m.uordblks + m.hblkhd;
#else
    return 0;
#endif
}

double mib(std::size_t bytes) { return double(bytes) / 1048576.0; }

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    std::size_t k = std::size_t(std::ceil(p * double(v.size())));
    return v[std::min(v.size() - 1, k > 0 ? k - 1 : 0)];
}

Hierarchy loadOrBuild(const Options& o) {
    if (!o.cache.empty() && std::filesystem::exists(o.cache)) {
        try {
            Hierarchy h = readHierarchy(o.cache);
            if (h.warnings.empty() && h.isValid() && h.levelCount() >= 2) {
                std::printf("hierarchy read from %s\n", o.cache.c_str());
                return h;
            }
        } catch (const Error& e) {
            std::printf("cache %s unusable (%s): rebuilding\n", o.cache.c_str(), e.what());
        }
    }
    DemoOptions d;
    d.scene = DemoScene::Halos;
    d.points = o.points;
    const auto t0 = Clock::now();
    Hierarchy h = buildHierarchy(generateDemoScene(d));
    std::printf("hierarchy built in %.1f s\n", secondsSince(t0));
    if (!o.cache.empty()) {
        writeHierarchy(o.cache, h, {"demo:halos?points=" + std::to_string(o.points) + "&seed=1", 0, 0});
        std::printf("hierarchy cached in %s\n", o.cache.c_str());
    }
    return h;
}

// The scripted path, frame i: a turn around the vertical axis every 500 frames, the elevation swinging
// between 10 and 60 degrees (period 1,300 frames), a dolly zoom between 0.65 and 1.35 of the framing
// distance (period 900) and a pan of the centre by up to 0.15 of the bounding radius along the view's right
// and up axes (periods 700 and 1,100).
Camera pathCamera(const Camera& base, const Bounds& bounds, int i) {
    const double f = double(i);
    const double radius = 0.5 * bounds.diagonal();
    const double azimuth = 2.0 * kPi * f / 500.0;
    const double elevation = (35.0 + 25.0 * std::sin(2.0 * kPi * f / 1300.0)) * kPi / 180.0;
    const double distance = base.distance() * (1.0 + 0.35 * std::sin(2.0 * kPi * f / 900.0));
    const glm::dvec3 direction(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                               std::sin(elevation)); // from the centre towards the eye
    const glm::dvec3 up(0.0, 0.0, 1.0);
    const glm::dvec3 right = glm::normalize(glm::cross(-direction, up));
    const glm::dvec3 viewUp = glm::cross(right, -direction);
    Camera c = base;
    c.centre = bounds.centre() + 0.15 * radius * (std::sin(2.0 * kPi * f / 700.0) * right +
                                                  std::sin(2.0 * kPi * f / 1100.0) * viewUp);
    c.eye = c.centre + distance * direction;
    c.up = up;
    return c;
}

double unit(std::mt19937& rng) { return double(rng()) / 4294967296.0; }

// Edit number k: an opacity edit, a colour edit and a range change in turn, drawn from `rng`.
TransferFunction edit(const TransferFunction& original, TransferFunction tf, int k, std::mt19937& rng) {
    const double span = original.rangeMax - original.rangeMin;
    switch (k % 3) {
    case 0: { // opacity: a zero band below a, a ramp to the peak at b
        const double a = 0.05 + 0.35 * unit(rng), b = a + 0.05 + 0.5 * unit(rng), peak = 0.3 + 0.7 * unit(rng);
        tf.opacities = {{0.0, 0.0}, {a, 0.0}, {std::min(b, 1.0), peak}, {1.0, peak}};
        break;
    }
    case 1: { // colour: three random linear colours
        tf.colors.clear();
        for (double t : {0.0, 0.5, 1.0})
            tf.colors.push_back({t, glm::dvec3(unit(rng), unit(rng), unit(rng))});
        break;
    }
    default: // range: each end moved inwards by up to 20% of the data range
        tf.rangeMin = original.rangeMin + 0.2 * span * unit(rng);
        tf.rangeMax = original.rangeMax - 0.2 * span * unit(rng);
        break;
    }
    tf.validate();
    return tf;
}

struct FrameRecord {
    int level = 0;
    bool stopped = false; // a refinement frame after the user stopped
    double seconds = 0.0;
    std::size_t rss = 0;
    std::size_t heap = 0; // heapInUse() after the frame
};

bool parseSize(const std::string& s, int& w, int& h) {
    const auto x = s.find('x');
    if (x == std::string::npos) return false;
    w = std::atoi(s.substr(0, x).c_str());
    h = std::atoi(s.substr(x + 1).c_str());
    return w > 0 && h > 0;
}

} // namespace

int main(int argc, char** argv) {
    tuneAllocatorForLongSessions(); // as the workbench and the CLI do
    Options o;
    o.cache = std::filesystem::absolute(argv[0]).parent_path();
    bool noCache = false;
    std::string cachePath;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool hasValue = i + 1 < argc;
        if (a == "--no-cache") noCache = true;
        else if (a == "--no-rss-check") o.rssCheck = false;
        else if (a == "--trace-memory") o.traceMemory = true;
        else if (a == "--moving-level" && hasValue) {
            const std::string v = argv[++i];
            o.movingLevel = v == "auto" ? -1 : v == "dynamic" ? -2 : std::atoi(v.c_str());
        }
        else if (a == "--frames" && hasValue) o.frames = std::atoi(argv[++i]);
        else if (a == "--points" && hasValue) o.points = std::stoul(argv[++i]);
        else if (a == "--block" && hasValue) o.block = std::max(1, std::atoi(argv[++i]));
        else if (a == "--warmup" && hasValue) o.warmup = std::max(0, std::atoi(argv[++i]));
        else if (a == "--edit-every" && hasValue) o.editEvery = std::max(1, std::atoi(argv[++i]));
        else if (a == "--stop-every" && hasValue) o.stopEvery = std::max(2, std::atoi(argv[++i]));
        else if (a == "--budget-ms" && hasValue) o.budgetSeconds = std::atof(argv[++i]) / 1000.0;
        else if (a == "--max-growth" && hasValue) o.maxGrowthPercent = std::atof(argv[++i]);
        else if (a == "--cache" && hasValue) cachePath = argv[++i];
        else if (a == "--size" && hasValue) {
            if (!parseSize(argv[++i], o.width, o.height)) {
                std::fprintf(stderr, "--size wants WxH, e.g. 384x384\n");
                return 2;
            }
        } else {
            std::fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (o.frames < 1) {
        std::fprintf(stderr, "--frames must be at least 1\n");
        return 2;
    }
    if (noCache) o.cache.clear();
    else if (!cachePath.empty()) o.cache = cachePath;
    else o.cache /= "soak_halos_" + std::to_string(o.points) + ".slabh";

    try {
        Hierarchy hierarchy = loadOrBuild(o);
        const std::vector<std::shared_ptr<const Volume>> levels = hierarchy.levels; // finest first
        hierarchy = {};
        std::vector<std::size_t> points;
        for (const auto& l : levels)
            points.push_back(l->pointCount());
        const Volume& finest = *levels.front();
        std::size_t field = 0;
        for (std::size_t f = 0; f < finest.fields.size(); ++f)
            if (finest.fields[f].name == "temperature") field = f;
        const FieldStats& st = finest.fields[field].stats;
        TransferFunction original = TransferFunction::ramp(st.min, st.max, 0.8);
        original.unitDistance = finest.bounds().diagonal() / 20.0;
        TransferFunction tf = original;

        PipelineSettings ps; // the workbench's: 25 slabs, hull, one thread per core
        FramePipeline pipeline;
        pipeline.setSettings(ps);
        CompositorSettings cs;
        cs.width = o.width;
        cs.height = o.height;
        CpuCompositor compositor(cs);
        auto table = std::make_shared<const TransferTable>(tf);
        pipeline.setTransferTable(table);
        compositor.setTransferTable(table);
        const Camera base = Camera::isometric(finest.bounds(), Projection::Perspective);

        std::printf("\nsoak: %d frames, halos %zu points (field %s), levels", o.frames, o.points,
                    finest.fields[field].name.c_str());
        for (std::size_t k = 0; k < levels.size(); ++k)
            std::printf(" %zu:%zu", k, points[k]);
        std::printf(" (0 = finest)\n");
        std::printf("frames: FramePipeline (25 slabs, hull, %d hardware threads) + CpuCompositor %dx%d per fragment, "
                    "perspective; camera path: a turn every 500 frames, elevation 10-60 deg, zoom 0.65-1.35, pan; "
                    "moving frames draw the level Auto picks (budget %.0f ms on the last measured meshing time of "
                    "each level; %s), after every %d moving frames the user stops and the view refines one level per "
                    "frame down to the finest, as the workbench does (refinement frames); a transfer-function edit "
                    "(opacity, colour, range in turn) every %d frames; RSS sampled after every frame; warm-up %d "
                    "frames\n\n",
                    int(std::thread::hardware_concurrency()), o.width, o.height, 1e3 * o.budgetSeconds,
                    o.movingLevel == -1   ? "fixed after the first two stops at its most frequent pick"
                    : o.movingLevel == -2 ? "at every frame"
                                          : "overridden by --moving-level",
                    o.stopEvery,
                    o.editEvery, o.warmup);
        std::printf("| frames | levels drawn (level x frames) | median ms | p95 ms | max ms | finest (refined) frames median ms "
                    "| RSS MiB median | RSS MiB max | heap in use MiB at end |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
        std::fflush(stdout);

        std::mt19937 rng(7);
        std::vector<double> times(levels.size(), std::nan(""));
        std::vector<FrameRecord> frames;
        frames.reserve(std::size_t(o.frames));
        int incomplete = 0, edits = 0, emptyImages = 0, stops = 0;
        ImageRgba shown;
        auto printBlock = [&](int begin, int end) {
            std::vector<double> all, stopped;
            std::map<int, int> perLevel;
            std::size_t maxRss = 0;
            std::vector<double> rss;
            for (int i = begin; i < end; ++i) {
                rss.push_back(double(frames[std::size_t(i)].rss));
                const FrameRecord& r = frames[std::size_t(i)];
                all.push_back(r.seconds);
                if (r.stopped && r.level == 0) stopped.push_back(r.seconds);
                ++perLevel[r.level];
                maxRss = std::max(maxRss, r.rss);
            }
            std::ostringstream lv;
            for (const auto& [level, count] : perLevel)
                lv << (lv.tellp() > 0 ? ", " : "") << level << " x " << count;
            const FrameRecord& last = frames[std::size_t(end - 1)];
            std::printf("| %d-%d | %s | %.1f | %.1f | %.1f | %.0f | %.1f | %.1f | %.1f |\n", begin + 1, end,
                        lv.str().c_str(), 1e3 * median(all), 1e3 * percentile(all, 0.95),
                        1e3 * *std::max_element(all.begin(), all.end()), 1e3 * median(stopped), median(rss) / 1048576.0, mib(maxRss),
                        mib(last.heap));
            std::fflush(stdout);
        };

        int frozen = -1, frozenAt = -1;                        // the fixed moving level, and from which frame
        std::vector<int> calibration(levels.size(), 0); // Auto's picks between the first and second stop
        int moving = 0;   // moving frames so far: the position along the path
        int refine = -1;  // the level the next refinement frame draws; -1 while moving
        int drawn = int(levels.size()) - 1;
        for (int i = 0; i < o.frames; ++i) {
            if (i > 0 && i % o.editEvery == 0) {
                tf = edit(original, tf, edits++, rng);
                table = std::make_shared<const TransferTable>(tf);
                pipeline.setTransferTable(table);
                compositor.setTransferTable(table);
            }
            FrameRecord r;
            r.stopped = refine >= 0;
            if (o.movingLevel == -1 && frozen < 0 && moving == 2 * o.stopEvery && !r.stopped) {
                frozen = int(std::max_element(calibration.begin(), calibration.end()) - calibration.begin());
                frozenAt = i;
            }
            if (r.stopped) r.level = refine;
            else if (o.movingLevel >= 0) r.level = std::min(o.movingLevel, int(levels.size()) - 1);
            else if (frozen >= 0) r.level = frozen;
            else r.level = chooseAutoLevel(times, points, o.budgetSeconds);
            if (!r.stopped && moving >= o.stopEvery && frozen < 0) ++calibration[std::size_t(r.level)];
            const Camera camera = pathCamera(base, finest.bounds(), r.stopped ? moving - 1 : moving);
            const auto t0 = Clock::now();
            if (pipeline.volume() != levels[std::size_t(r.level)]) pipeline.setVolume(levels[std::size_t(r.level)], field);
            const FrameStats stats = pipeline.render(camera, compositor);
            shown = compositor.flattened(); // what the display would get
            r.seconds = secondsSince(t0);
            r.rss = residentBytes();
            r.heap = heapInUse();
            if (!stats.complete) ++incomplete;
            // As the viewport: Auto goes by the worker's time of a frame that meshed, which does not include
            // compositing (the viewport composites on the GUI thread).
            if (stats.complete && !stats.reusedMeshes)
                times[std::size_t(r.level)] = stats.totalSeconds - stats.consumeSeconds;
            if (r.stopped && r.level == 0 && stats.triangles == 0) ++emptyImages;
            drawn = r.level;
            if (r.stopped) {
                refine = drawn > 0 ? drawn - 1 : -1;
            } else if (++moving % o.stopEvery == 0) {
                refine = drawn > 0 ? drawn - 1 : -1; // the user stops: refine one level per frame to the finest
                ++stops;
            }
            if (o.traceMemory && !frames.empty() && r.heap != frames.back().heap)
                std::printf("frame %d, level %d, %.1f ms: heap in use %+.2f MiB, RSS %+.2f MiB\n", i + 1, r.level,
                            1e3 * r.seconds, (double(r.heap) - double(frames.back().heap)) / 1048576.0,
                            (double(r.rss) - double(frames.back().rss)) / 1048576.0);
            frames.push_back(r);
            if ((i + 1) % o.block == 0 || i + 1 == o.frames) printBlock(i + 1 - ((i % o.block) + 1), i + 1);
        }

        // Memory: the typical resident memory (the median of the samples) of the warm-up against that of
        // every block after it; a leak raises it block by block. The peaks (sampled right after a frame of the
        // finest level, whose meshes depend on the view) are shown too.
        const int warm = std::min(o.warmup, o.frames);
        const auto rssMedian = [&](int begin, int end) {
            std::vector<double> v;
            for (int i = begin; i < end; ++i)
                v.push_back(double(frames[std::size_t(i)].rss));
            return median(v);
        };
        std::size_t warmPeak = 0, afterPeak = 0;
        for (int i = 0; i < o.frames; ++i) {
            std::size_t& peak = i < warm ? warmPeak : afterPeak;
            peak = std::max(peak, frames[std::size_t(i)].rss);
        }
        std::printf("\n%d frames (%d moving, %d refining after %d stops), %d transfer-function edits, %d incomplete "
                    "frames, %d finest frames without a triangle\n",
                    o.frames, moving, o.frames - moving, stops, edits, incomplete, emptyImages);
        if (frozen >= 0)
            std::printf("moving frames: Auto's picks until frame %d, then level %d (%zu points), its most frequent "
                        "pick between the first two stops\n",
                        frozenAt, frozen, points[std::size_t(frozen)]);
        else if (o.movingLevel == -2)
            std::printf("moving frames: Auto's pick at every frame\n");
        bool ok = incomplete == 0 && emptyImages == 0;
        if (warm == 0 || warm >= o.frames) {
            std::printf("RSS: no frame after the warm-up of %d frames; growth not measured (median %.1f MiB, peak "
                        "%.1f MiB)\n",
                        warm, mib(std::size_t(rssMedian(0, o.frames))), mib(std::max(warmPeak, afterPeak)));
        } else {
            const double base = rssMedian(0, warm);
            double worst = 0.0;
            int worstBlock = warm;
            for (int b = warm; b < o.frames; b += o.block) {
                const double m = rssMedian(b, std::min(o.frames, b + o.block));
                if (m > worst) {
                    worst = m;
                    worstBlock = b;
                }
            }
            const double growth = 100.0 * (worst / base - 1.0);
            std::printf("RSS: median %.1f MiB during the warm-up (frames 1-%d), largest block median after it %.1f MiB "
                        "(frames %d-%d): growth %+.2f%% (limit %.1f%%); peaks %.1f and %.1f MiB (%+.2f%%); after "
                        "the last frame %.1f MiB\n",
                        base / 1048576.0, warm, worst / 1048576.0, worstBlock + 1, std::min(o.frames, worstBlock + o.block),
                        growth, o.maxGrowthPercent, mib(warmPeak), mib(afterPeak),
                        100.0 * (double(afterPeak) / double(warmPeak) - 1.0), mib(frames.back().rss));
            if (o.rssCheck && growth > o.maxGrowthPercent) {
                std::printf("FAIL: resident memory grew by more than %.1f%% after the warm-up\n", o.maxGrowthPercent);
                ok = false;
            }
            // Frame-time stability: the per-block medians and 95th percentiles after the warm-up.
            std::vector<double> medians, p95s, stoppedMedians;
            for (int b = warm; b < o.frames; b += o.block) {
                std::vector<double> all, stopped;
                for (int i = b; i < std::min(o.frames, b + o.block); ++i) {
                    all.push_back(frames[std::size_t(i)].seconds);
                    if (frames[std::size_t(i)].stopped && frames[std::size_t(i)].level == 0) stopped.push_back(frames[std::size_t(i)].seconds);
                }
                medians.push_back(median(all));
                p95s.push_back(percentile(all, 0.95));
                if (!stopped.empty()) stoppedMedians.push_back(median(stopped));
            }
            auto spread = [](const std::vector<double>& v, const char* what) {
                if (v.empty()) return;
                const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
                std::printf("  %s: %.1f to %.1f ms over the blocks after the warm-up (max/min %.2f; last/first %.2f)\n",
                            what, 1e3 * *lo, 1e3 * *hi, *hi / *lo, v.back() / v.front());
            };
            std::printf("frame times after the warm-up:\n");
            spread(medians, "block median");
            spread(p95s, "block 95th percentile");
            spread(stoppedMedians, "finest (refined) frames, block median");
        }
        std::printf("%s\n", ok ? "PASS" : "FAIL");
        return ok ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "soak_bench: %s\n", e.what());
        return 2;
    }
}
