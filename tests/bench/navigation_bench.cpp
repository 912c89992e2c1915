// SPDX-License-Identifier: BSD-3-Clause
// Navigation in the workbench's own viewport: a scripted 360-degree left drag over the halos scene's
// hierarchy, mouse moves at 60 Hz, GL compositing (llvmpipe here), Auto levels with the workbench's default
// budget. Reports the frames drawn per second during the drag, the share of frames within the budget, the
// frame times and the levels Auto drew. Needs a display (run under xvfb-run with QT_QPA_PLATFORM=xcb).
//
//   navigation_bench [--points N] [--size WxH] [--budget-ms MS] [--hierarchy FILE.slabh] [--turns N]
//                    [--move-hz HZ] [--fields N] [--memory-only 1] [--occupancy on|off|off,on]
// --memory-only 1 prints the memory lines and ends the process at once, everything still allocated (under a heap
// profiler such as heaptrack, what viewing holds then shows as "leaked", by call site).
// --hierarchy caches the built hierarchy: read when the file exists, written after building otherwise.
#include "bench_support.h"

#include "data/memory_budget.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "transfer_function_dock.h"
#include "viewport.h"
#include "model/session.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QEventLoop>
#include <QTest>
#include <QTimer>

#include <cmath>
#include <malloc.h>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace slabcast;
using bench::Clock;

namespace {

struct Options {
    std::size_t points = 2'500'000;
    int width = 1024, height = 768;
    double budgetMs = 33.0; // the level dock's default
    std::string hierarchyPath;
    int turns = 1;
    double moveHz = 60.0;
    std::size_t fields = 0; ///< keep only the first N fields of the scene (0: all)
    bool memoryOnly = false;
    std::vector<bool> occupancy{true}; ///< --occupancy on|off|off,on: the drags with and/or without it
};

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string key = argv[i];
        const char* value = argv[i + 1];
        if (key == "--points") o.points = std::stoul(value);
        else if (key == "--size") std::sscanf(value, "%dx%d", &o.width, &o.height);
        else if (key == "--budget-ms") o.budgetMs = std::stod(value);
        else if (key == "--hierarchy") o.hierarchyPath = value;
        else if (key == "--turns") o.turns = std::stoi(value);
        else if (key == "--move-hz") o.moveHz = std::stod(value);
        else if (key == "--fields") o.fields = std::stoul(value);
        else if (key == "--memory-only") o.memoryOnly = std::stoi(value) != 0;
        else if (key == "--occupancy") {
            o.occupancy.clear();
            std::stringstream in(value);
            for (std::string item; std::getline(in, item, ',');) {
                if (item != "on" && item != "off") {
                    std::fprintf(stderr, "navigation_bench: --occupancy takes on, off or off,on\n");
                    std::exit(2);
                }
                o.occupancy.push_back(item == "on");
            }
        }
        else {
            std::fprintf(stderr, "navigation_bench: unknown option %s\n", key.c_str());
            std::exit(2);
        }
    }
    return o;
}

Hierarchy loadOrBuild(const Options& o) {
    if (!o.hierarchyPath.empty() && std::filesystem::exists(o.hierarchyPath)) {
        Hierarchy h = readHierarchy(o.hierarchyPath);
        if (h.levels.front()->pointCount() == o.points &&
            (o.fields == 0 || h.levels.front()->fields.size() == o.fields))
            return h;
        std::printf("%s holds %zu points, not %zu: building anew\n", o.hierarchyPath.c_str(),
                    h.levels.front()->pointCount(), o.points);
    }
    DemoOptions demo;
    demo.scene = DemoScene::Halos;
    demo.points = o.points;
    const auto t0 = Clock::now();
    Volume volume = generateDemoScene(demo);
    if (o.fields > 0 && o.fields < volume.fields.size()) volume.fields.resize(o.fields);
    HierarchyOptions options;
    options.threads = 0;
    Hierarchy h = buildHierarchy(volume, options);
    std::printf("built the hierarchy of %zu points in %.1f s\n", o.points, bench::secondsSince(t0));
    if (!o.hierarchyPath.empty()) writeHierarchy(o.hierarchyPath, h, {"halos", 0, 0});
    return h;
}

/// Resident memory of this process in bytes (VmRSS).
double residentBytes() {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0.0;
    char line[256];
    double kib = 0.0;
    while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, "VmRSS:", 6) == 0) kib = std::atof(line + 6);
    std::fclose(f);
    return kib * 1024.0;
}

/// Bytes the allocator hands out now (heap chunks in use plus blocks mapped alone).
double heapInUseBytes() {
    const struct mallinfo2 m = mallinfo2();
    return double(m.uordblks) + double(m.hblkhd);
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
}

void send(Viewport& vp, QEvent::Type type, QPoint p, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent event(type, QPointF(p), QPointF(vp.mapToGlobal(p)), button, buttons, Qt::NoModifier);
    QCoreApplication::sendEvent(&vp, &event);
}

struct Frame {
    int level;
    int divisor; // composited at 1/divisor of the resolution per side
    double pipelineSeconds;  // transform, slice, mesh on the worker
    double compositeSeconds; // the copy into the frame buffer and the GL composite
    double seconds;
    double at; // since the press
};

/// One left drag turning the view by `turns` full turns (a drag of the viewport's height is half a turn),
/// one move every 1/moveHz seconds; returns the frames drawn between the press and the release.
std::vector<Frame> drag(Viewport& vp, double turns, double moveHz, double& dragSeconds) {
    std::vector<Frame> frames;
    QElapsedTimer clock;
    auto connection = QObject::connect(&vp, &Viewport::frameRendered, [&](int level, const FrameStats& st, double s) {
        frames.push_back({level, vp.lastDivisor(), st.totalSeconds, st.consumeSeconds, s,
                          double(clock.nsecsElapsed()) * 1e-9});
    });
    const int stepPixels = 4;
    const int moves = int(std::lround(2.0 * vp.height() * turns / stepPixels));
    QPoint p(vp.width() / 2, vp.height() / 2);
    clock.start();
    send(vp, QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
    // Moves come at the mouse's rate from a timer; in between the event loop sleeps or works (paints,
    // arriving frames), as it does for a user: no busy waiting to steal a core from the pipeline.
    QEventLoop loop;
    QTimer timer;
    timer.setTimerType(Qt::PreciseTimer);
    timer.setInterval(std::max(1, int(std::lround(1000.0 / moveHz))));
    int sent = 0;
    QObject::connect(&timer, &QTimer::timeout, [&] {
        if (sent == moves) {
            timer.stop();
            loop.quit();
            return;
        }
        p.rx() += stepPixels;
        send(vp, QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton);
        ++sent;
    });
    timer.start();
    loop.exec();
    // The last move's frame belongs to the drag.
    const auto lastCount = frames.size();
    QElapsedTimer tail;
    tail.start();
    while (frames.size() == lastCount && tail.elapsed() < 2000)
        QCoreApplication::processEvents(QEventLoop::AllEvents | QEventLoop::WaitForMoreEvents, 5);
    dragSeconds = double(clock.nsecsElapsed()) * 1e-9;
    send(vp, QEvent::MouseButtonRelease, p, Qt::LeftButton, Qt::NoButton);
    QObject::disconnect(connection);
    return frames;
}

} // namespace

int main(int argc, char** argv) {
    tuneAllocatorForLongSessions(); // as the workbench does
    QApplication app(argc, argv);
    const Options o = parse(argc, argv);
    const double rssStart = residentBytes();
    Hierarchy hierarchy = loadOrBuild(o);
    const double rssLoadedBeforeTrim = residentBytes();
    malloc_trim(0); // what the heap keeps of the reader's freed buffers is not the data's
    const double rssLoaded = residentBytes();
    const double heapLoaded = heapInUseBytes();
    std::printf("memory: %.0f MiB after reading, %.0f MiB after malloc_trim\n", rssLoadedBeforeTrim / 1048576.0,
                rssLoaded / 1048576.0);
    std::printf("levels:");
    for (const auto& level : hierarchy.levels) std::printf(" %zu", level->pointCount());
    std::printf("\n");

    Viewport vp;
    vp.resize(o.width, o.height);
    vp.show();
    if (!QTest::qWaitForWindowExposed(&vp)) {
        std::fprintf(stderr, "navigation_bench: no window (needs a display)\n");
        return 1;
    }
    QTest::qWait(50);
    std::printf("GL renderer: %s, viewport %dx%d\n", vp.renderer().toUtf8().constData(), vp.width(), vp.height());
    const Volume& finest = *hierarchy.levels.front();
    // The workbench's defaults: the session's picture settings and the data's boundary surface (occupancy).
    const Session defaults;
    vp.setPictureSettings(defaults.slicing, defaults.boundary, defaults.classification);
    vp.setBoundary(hierarchy.boundary);
    vp.setOccupancy(o.occupancy.front());
    vp.setLevels(hierarchy.levels, true);
    vp.setTransferFunction(defaultTransferFunction(finest.fields.front(), finest.bounds()));
    vp.setLevelChoice(true, 0, o.budgetMs * 1e-3);
    auto waitIdle = [&vp](int ms) {
        QElapsedTimer t;
        t.start();
        while ((vp.framePending() || vp.compositing()) && t.elapsed() < ms)
            QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    };
    FrameStats finestStats;
    auto statsConnection = QObject::connect(&vp, &Viewport::frameRendered, [&](int level, const FrameStats& st, double) {
        if (level == 0) finestStats = st;
    });
    const auto t0 = Clock::now();
    waitIdle(120'000);
    QObject::disconnect(statsConnection);
    const double rssViewing = residentBytes();
    const double heapViewing = heapInUseBytes();
    std::printf("first full refinement (finest level drawn): %.2f s\n", bench::secondsSince(t0));
    // Memory: what the levels hold, and what viewing the finest level adds beyond them. One copy of the
    // frame's meshes: per vertex a 2D position and a value (12 bytes), per visible triangle 3 indices (12).
    double dataBytes = 0.0;
    for (const auto& level : hierarchy.levels)
        dataBytes += double(level->pointCount()) * double(sizeof(glm::vec3) + sizeof(float) * level->fields.size());
    const double n = double(finest.pointCount());
    const double meshBytes = double(finestStats.points) * 12.0 + double(finestStats.triangles) * 12.0;
    std::printf("memory: resident %.0f MiB at start, %.0f MiB with the hierarchy (levels hold %.1f bytes per point "
                "of the finest level: %zu fields), %.0f MiB viewing the finest level\n",
                rssStart / 1048576.0, rssLoaded / 1048576.0, dataBytes / n, finest.fields.size(),
                rssViewing / 1048576.0);
    std::printf("memory: viewing adds %.1f bytes per point; one copy of the frame's meshes is %.1f bytes per point "
                "(%zu triangles); resident minus start minus one mesh copy: %.1f bytes per point\n",
                (rssViewing - rssLoaded) / n, meshBytes / n, finestStats.triangles,
                (rssViewing - rssStart - meshBytes) / n);
    std::printf("memory: of what viewing adds, %.1f bytes per point are allocated (malloc) and %.1f are not (the GL "
                "driver's buffers and textures, pages the heap keeps)\n",
                (heapViewing - heapLoaded) / n, ((rssViewing - rssLoaded) - (heapViewing - heapLoaded)) / n);
    if (o.memoryOnly) {
        std::fflush(stdout);
        std::_Exit(0);
    }

    std::printf("\n| occupancy | resolution while navigating | points | size | budget ms | drag s | frames | frames/s | within budget | "
                "frame ms median | frame ms p95 | pipeline ms median | composite ms median | gap ms p95 | levels drawn "
                "(points: frames) | resolution (1/divisor: frames) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    // Side by side in one run: the full-resolution drag first, then with the resolution reduced.
    for (const bool occupancy : o.occupancy) {
        for (const bool reduce : {false, true}) {
            vp.setOccupancy(occupancy);
            vp.setReducedResolutionWhileNavigating(reduce);
            // A warm-up drag of half a turn: Auto learns the levels' times, as in the first second of any
            // drag.
            double warmSeconds = 0.0;
            drag(vp, 0.5, o.moveHz, warmSeconds);
            waitIdle(120'000);

            double dragSeconds = 0.0;
            const std::vector<Frame> frames = drag(vp, o.turns, o.moveHz, dragSeconds);
            waitIdle(120'000);

            std::vector<double> times, pipelineTimes, compositeTimes;
            std::map<int, int> perLevel;
            std::map<int, int> perDivisor;
            int within = 0;
            for (const Frame& f : frames) {
                times.push_back(f.seconds * 1e3);
                pipelineTimes.push_back(f.pipelineSeconds * 1e3);
                compositeTimes.push_back(f.compositeSeconds * 1e3);
                perLevel[f.level]++;
                perDivisor[f.divisor]++;
                if (f.seconds * 1e3 <= o.budgetMs) ++within;
            }
            std::vector<double> gaps;
            for (std::size_t i = 1; i < frames.size(); ++i)
                gaps.push_back((frames[i].at - frames[i - 1].at) * 1e3);
            const double fps = double(frames.size()) / dragSeconds;
            std::string levels;
            for (const auto& [level, count] : perLevel)
                levels += (levels.empty() ? "" : ", ") +
                          std::to_string(hierarchy.levels[std::size_t(level)]->pointCount()) + ": " +
                          std::to_string(count);
            std::string divisors;
            for (const auto& [divisor, count] : perDivisor)
                divisors += (divisors.empty() ? "1/" : ", 1/") + std::to_string(divisor) + ": " +
                            std::to_string(count);
            std::printf("| %s | %s | %zu | %dx%d | %.0f | %.2f | %zu | %.1f | %.1f%% | %.1f | %.1f | %.1f | "
                        "%.1f | %.1f | %s | %s |\n",
                        occupancy ? "on" : "off", reduce ? "reduced (default)" : "full", o.points, vp.width(),
                        vp.height(), o.budgetMs, dragSeconds, frames.size(), fps,
                        frames.empty() ? 0.0 : 100.0 * within / double(frames.size()), bench::median(times),
                        percentile(times, 0.95), bench::median(pipelineTimes), bench::median(compositeTimes),
                        percentile(gaps, 0.95), levels.c_str(), divisors.c_str());
            std::fflush(stdout);
        }
    }
    return 0;
}
