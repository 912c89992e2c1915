// SPDX-License-Identifier: BSD-3-Clause
// Hierarchy build (time, peak memory, level sizes) for demo scenes and the real data sets, and the time to
// the first drawable level when opening a hierarchy from disk and over a loopback HTTP server at 1 MB/s.
// Run: build/tests/bench/hierarchy_bench [--points 100000,1000000,2500000] [--no-real]
#include "bench_support.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "io/volume_reader.h"
#include "net/hierarchy_loader.h"

#include "../net/loopback_server.h"

#include <QCoreApplication>
#include <QElapsedTimer>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace slabcast;

namespace {

using namespace slabcast::bench;



// Peak resident memory since the last reset (VmHWM), in bytes; reset by writing 5 to clear_refs.
std::size_t peakResident() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stoul(line.substr(6)) * 1024;
    return 0;
}
std::size_t resident() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmRSS:", 0) == 0) return std::stoul(line.substr(6)) * 1024;
    return 0;
}
void resetPeak() {
    std::ofstream("/proc/self/clear_refs") << "5";
}

std::string levels(const Hierarchy& h) {
    std::ostringstream s;
    for (std::size_t k = 0; k < h.levelCount(); ++k)
        s << (k ? " / " : "") << h.levelCounts[k];
    return s.str();
}

std::string ratios(const Hierarchy& h) {
    std::ostringstream s;
    s.precision(3);
    for (std::size_t k = 1; k < h.levelCount(); ++k)
        s << (k > 1 ? ", " : "") << h.reports[k].ratio;
    return s.str();
}

void row(const std::string& name, const Volume& volume) {
    const std::size_t before = resident();
    resetPeak();
    const auto t0 = Clock::now();
    const Hierarchy h = buildHierarchy(volume);
    const double seconds = secondsSince(t0);
    const std::size_t peak = peakResident();
    const double extra = double(peak > before ? peak - before : 0);
    std::printf("| %s | %zu | %.2f | %.0f | %.0f | %s | %s |\n", name.c_str(), volume.pointCount(), seconds,
                extra / 1048576.0, extra / double(volume.pointCount()), levels(h).c_str(), ratios(h).c_str());
    std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    std::vector<std::size_t> sizes{100'000, 1'000'000, 2'500'000};
    bool real = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--no-real") real = false;
        if (a == "--points" && i + 1 < argc) {
            sizes.clear();
            std::stringstream in(argv[++i]);
            std::string item;
            while (std::getline(in, item, ','))
                sizes.push_back(std::stoul(item));
        }
    }
    std::printf("| data | points | build s | peak MiB above the input | bytes per point | level sizes (finest first) "
                "| ratios |\n|---|---|---|---|---|---|---|\n");
    const std::filesystem::path data(SLABCAST_SHARED_DATA);
    if (real) {
        for (const char* f : {"post/post.vtk", "fire_ug/fire_ug.vtu", "bluntfin/bluntfinxyz.bin",
                              "enzo_amr/enzo_points.csv"}) {
            if (!std::filesystem::exists(data / f)) continue;
            ReadOptions o;
            o.keepCells = false;
            row(f, readVolume(data / f, o));
        }
    }
    Hierarchy largest;
    for (std::size_t n : sizes) {
        DemoOptions d;
        d.points = n;
        const Volume v = generateDemoScene(d);
        row("halos " + std::to_string(n / 1000) + "K", v);
        if (n == sizes.back()) largest = buildHierarchy(v);
    }

    // Time to the first drawable level of the largest hierarchy: from disk, and over HTTP at 1 MB/s.
    const std::filesystem::path path = std::filesystem::temp_directory_path() / "slabcast_bench.slabh";
    const std::string bytes = hierarchyBytes(largest, {"halos", 0, 0});
    writeHierarchy(path, largest, {"halos", 0, 0});
    const auto t0 = Clock::now();
    double first = -1.0;
    readHierarchy(path, [&](std::size_t b, const std::shared_ptr<const Volume>&) {
        if (b == 0) first = secondsSince(t0);
    });
    const double all = secondsSince(t0);
    std::printf("\n%zu points, %.1f MB file: first level drawable after %.3f s from disk (all levels %.2f s)\n",
                largest.levelCounts[0], double(bytes.size()) / 1e6, first, all);

    test::LoopbackServer server(QByteArray::fromStdString(bytes), 16384, 16); // 1 MB/s
    HierarchyLoader loader;
    QElapsedTimer timer;
    qint64 firstMs = -1;
    qint64 sentAtFirst = 0;
    bool done = false;
    QObject::connect(&loader, &HierarchyLoader::levelReady, [&](int b, std::shared_ptr<const Volume>) {
        if (b == 0) {
            firstMs = timer.elapsed();
            sentAtFirst = server.sent();
            loader.cancel(); // the rest would take a minute at 1 MB/s
        }
    });
    QObject::connect(&loader, &HierarchyLoader::finished, [&](bool, const QString&) { done = true; });
    timer.start();
    loader.load(server.url());
    while (!done && timer.elapsed() < 120000)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    std::printf("over HTTP at 1 MB/s: first level drawable after %.3f s (%lld of %zu bytes sent)\n",
                double(firstMs) / 1000.0, static_cast<long long>(sentAtFirst), bytes.size());
    std::filesystem::remove(path);
    return 0;
}
