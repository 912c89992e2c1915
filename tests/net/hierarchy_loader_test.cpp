// SPDX-License-Identifier: BSD-3-Clause
// Progressive loading of .slabh files from disk and over HTTP from a loopback server that throttles, cuts or
// stalls the transfer.
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "hierarchy_v1.h"
#include "loopback_server.h"
#include "net/hierarchy_loader.h"
#include "test_support.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QThreadPool>
#include <QTimer>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <random>

namespace slabcast {
namespace {

using test::LoopbackServer;

struct Fixture {
    Hierarchy hierarchy;
    std::string bytes;
};

const Fixture& fixture() {
    static const Fixture f = [] {
        DemoOptions d;
        d.points = 40000;
        Fixture x;
        HierarchyOptions o;
        o.minPoints = 300;
        x.hierarchy = buildHierarchy(generateDemoScene(d), o);
        x.bytes = hierarchyBytes(x.hierarchy, {"halos", 0, 0});
        return x;
    }();
    return f;
}

/// How long any wait for an event of a load may take before the test gives up: far beyond what a load takes
/// under a sanitizer on a busy machine, so that it is never what decides a test that works.
constexpr int kWaitMs = 120000;

/// Turns the event loop until `done()` or kWaitMs.
template <typename Done>
void spinUntil(Done&& done, int timeoutMs = kWaitMs) {
    QElapsedTimer timer;
    timer.start();
    while (!done() && timer.elapsed() < timeoutMs)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
}

/// The bytes of the fixture's file up to the end of block `b` (0 = coarsest): what levels 0..b need.
qint64 blockEnd(std::size_t b) {
    return qint64(test::headerOf(fixture().bytes).blockOffset(b + 1));
}

/// The bytes of the fixture's file up to the end of the boundary surface (the start of the first level).
qint64 boundaryEnd() {
    return qint64(test::headerOf(fixture().bytes).blockOffset(0));
}

/// The levels that the first `bytes` bytes of the fixture's file hold complete.
std::size_t levelsIn(qint64 bytes) {
    HierarchyStreamReader reader("prefix");
    reader.feed({reinterpret_cast<const std::byte*>(fixture().bytes.data()), std::size_t(bytes)});
    return reader.levelsComplete();
}

struct Recorder {
    std::vector<std::string> events; ///< "header", "boundary", "level 0", ..., "finished"
    std::shared_ptr<const BoundarySurface> boundary;
    std::vector<int> levels;
    std::vector<std::size_t> points;
    std::vector<qint64> serverSentAtLevel;
    bool done = false, complete = false;
    QString message;
};

/// Records the loader's levels and end into `r` until disconnected.
void record(HierarchyLoader& loader, Recorder& r, const LoopbackServer* server = nullptr) {
    QObject::connect(&loader, &HierarchyLoader::headerReady,
                     [&r](int, qint64) { r.events.push_back("header"); });
    QObject::connect(&loader, &HierarchyLoader::boundaryReady,
                     [&r](std::shared_ptr<const BoundarySurface> s) {
                         r.events.push_back("boundary");
                         r.boundary = std::move(s);
                     });
    QObject::connect(&loader, &HierarchyLoader::levelReady,
                     [&r, server](int k, std::shared_ptr<const Volume> v) {
                         r.events.push_back("level " + std::to_string(k));
                         r.levels.push_back(k);
                         r.points.push_back(v->pointCount());
                         r.serverSentAtLevel.push_back(server ? server->sent() : 0);
                     });
    QObject::connect(&loader, &HierarchyLoader::finished, [&r](bool complete, const QString& message) {
        r.events.push_back("finished");
        r.done = true;
        r.complete = complete;
        r.message = message;
    });
}

Recorder run(HierarchyLoader& loader, const QString& source, const LoopbackServer* server = nullptr) {
    Recorder r;
    record(loader, r, server);
    loader.load(source);
    spinUntil([&] { return r.done; });
    loader.disconnect();
    return r;
}

TEST(HierarchyLoader, FileLevelsArriveCoarsestFirst) {
    const Fixture& f = fixture();
    const auto path = test::scratchDir() / "h.slabh";
    test::writeFile(path, f.bytes);
    HierarchyLoader loader;
    const Recorder r = run(loader, QString::fromStdString(path.string()));
    ASSERT_TRUE(r.done);
    EXPECT_TRUE(r.complete) << r.message.toStdString();
    ASSERT_EQ(r.levels.size(), f.hierarchy.levelCount());
    for (std::size_t b = 0; b < r.levels.size(); ++b) {
        EXPECT_EQ(r.levels[b], int(b));
        EXPECT_EQ(r.points[b], f.hierarchy.levelCounts[f.hierarchy.levelCount() - 1 - b]);
    }
}

/// header, boundary (when `withBoundary`), every level coarsest first, finished: nothing else, in that order.
std::vector<std::string> expectedEvents(bool withBoundary) {
    std::vector<std::string> e{"header"};
    if (withBoundary) e.push_back("boundary");
    for (std::size_t b = 0; b < fixture().hierarchy.levelCount(); ++b)
        e.push_back("level " + std::to_string(b));
    e.push_back("finished");
    return e;
}

void expectFixtureSurface(const std::shared_ptr<const BoundarySurface>& s) {
    const BoundarySurface& want = *fixture().hierarchy.boundary;
    ASSERT_TRUE(s);
    EXPECT_EQ(s->source, want.source);
    ASSERT_EQ(s->positions.size(), want.positions.size());
    EXPECT_EQ(0, std::memcmp(s->positions.data(), want.positions.data(),
                             want.positions.size() * sizeof(glm::vec3)));
    EXPECT_EQ(s->triangles, want.triangles);
}

// Issue 17: the boundary surface comes before the first level, from a file and over HTTP; a version-1 file
// has none, and its levels come as before.
TEST(HierarchyLoader, BoundarySurfaceArrivesBeforeTheFirstLevel) {
    const Fixture& f = fixture();
    ASSERT_TRUE(f.hierarchy.boundary && !f.hierarchy.boundary->empty());
    const auto path = test::scratchDir() / "h.slabh";
    test::writeFile(path, f.bytes);
    HierarchyLoader loader;
    const Recorder file = run(loader, QString::fromStdString(path.string()));
    EXPECT_TRUE(file.complete) << file.message.toStdString();
    EXPECT_EQ(file.events, expectedEvents(true));
    expectFixtureSurface(file.boundary);

    // The server holds the body where the surface ends: the surface must arrive while it waits, no level.
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 16384, 2);
    server.pauseAt(boundaryEnd());
    Recorder http;
    record(loader, http, &server);
    loader.load(server.url());
    spinUntil([&] { return http.boundary || http.done; });
    ASSERT_TRUE(http.boundary) << http.message.toStdString();
    EXPECT_TRUE(http.levels.empty());
    EXPECT_FALSE(http.done);
    expectFixtureSurface(http.boundary);
    server.release();
    spinUntil([&] { return http.done; });
    loader.disconnect();
    EXPECT_TRUE(http.complete) << http.message.toStdString();
    EXPECT_EQ(http.events, expectedEvents(true));

    const std::string v1 = test::version1Bytes(f.bytes);
    const auto v1Path = test::scratchDir() / "v1.slabh";
    test::writeFile(v1Path, v1);
    const Recorder oldFile = run(loader, QString::fromStdString(v1Path.string()));
    EXPECT_TRUE(oldFile.complete) << oldFile.message.toStdString();
    EXPECT_EQ(oldFile.events, expectedEvents(false));
    LoopbackServer oldServer(QByteArray::fromStdString(v1), 65536, 2);
    const Recorder oldHttp = run(loader, oldServer.url(), &oldServer);
    EXPECT_TRUE(oldHttp.complete) << oldHttp.message.toStdString();
    EXPECT_EQ(oldHttp.events, expectedEvents(false));
}

// The server holds the body where the coarsest block ends, then where the finest block begins: each level
// must arrive while the server waits, i.e. before the transfer has gone on (an order, not a race between the
// loader and the server's pace).
TEST(HierarchyLoader, FirstLevelBeforeTheTransferEndsAt1MBPerSecond) {
    const Fixture& f = fixture();
    const std::size_t levels = f.hierarchy.levelCount();
    ASSERT_GE(levels, 3u);
    const qint64 size = qint64(f.bytes.size()), coarsest = blockEnd(0), allButFinest = blockEnd(levels - 2);
    EXPECT_LT(coarsest, size / 4) << "the format puts the coarsest level in the first quarter";
    // 16 KiB every 16 ms: 1 MB/s.
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 16384, 16);
    server.pauseAt(coarsest);
    HierarchyLoader loader;
    Recorder r;
    record(loader, r, &server);
    loader.load(server.url());
    spinUntil([&] { return !r.levels.empty() || r.done; });
    ASSERT_EQ(r.levels.size(), 1u) << "the coarsest level, and only it, as soon as its block is in";
    EXPECT_FALSE(r.done);
    EXPECT_TRUE(server.pausedAt());
    std::printf("  %lld bytes; coarsest level usable after %lld bytes had been sent\n", static_cast<long long>(size),
                static_cast<long long>(r.serverSentAtLevel[0]));

    server.pauseAt(allButFinest);
    server.release();
    spinUntil([&] { return r.levels.size() >= levels - 1 || r.done; });
    ASSERT_EQ(r.levels.size(), levels - 1) << "every level but the finest before the finest block is in";
    EXPECT_FALSE(r.done);
    EXPECT_LT(r.serverSentAtLevel.back(), size);

    server.release();
    spinUntil([&] { return r.done; });
    loader.disconnect();
    ASSERT_TRUE(r.done);
    EXPECT_TRUE(r.complete) << r.message.toStdString();
    ASSERT_EQ(r.levels.size(), levels);
    for (std::size_t b = 0; b < levels; ++b) {
        EXPECT_EQ(r.levels[b], int(b));
        EXPECT_EQ(r.points[b], f.hierarchy.levelCounts[levels - 1 - b]);
    }
}

// The server cuts the connection once it has handed 60% of the file to the system: the loader has exactly
// the levels complete in those bytes.
TEST(HierarchyLoader, CutTransferKeepsTheCompleteLevels) {
    const Fixture& f = fixture();
    const qint64 cut = qint64(f.bytes.size()) * 6 / 10;
    const std::size_t expected = levelsIn(cut);
    ASSERT_GE(expected, 1u);
    ASSERT_LT(expected, f.hierarchy.levelCount());
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 65536, 5, LoopbackServer::Stop::Cut, cut);
    HierarchyLoader loader;
    const Recorder r = run(loader, server.url(), &server);
    ASSERT_TRUE(r.done);
    EXPECT_FALSE(r.complete);
    EXPECT_EQ(r.levels.size(), expected);
    EXPECT_TRUE(r.message.contains("missing")) << r.message.toStdString();
}

// The server stops sending at a third of the file and keeps the connection open: the stall timeout ends the
// load (however long the machine takes to get there; nothing here is timed but the 500 ms of the stall).
TEST(HierarchyLoader, StalledServerTimesOut) {
    const Fixture& f = fixture();
    const qint64 stall = qint64(f.bytes.size()) / 3;
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 65536, 5, LoopbackServer::Stop::Stall, stall);
    HierarchyLoader loader;
    loader.setStallTimeout(500);
    const Recorder r = run(loader, server.url(), &server);
    ASSERT_TRUE(r.done) << "the stall must end the load";
    EXPECT_FALSE(r.complete);
    EXPECT_FALSE(r.message.isEmpty());
    EXPECT_LE(r.levels.size(), levelsIn(stall));
}

TEST(HierarchyLoader, ErrorsAreNamed) {
    const Fixture& f = fixture();
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 65536, 5);
    HierarchyLoader loader;
    const Recorder missing = run(loader, server.url("/missing.slabh"));
    EXPECT_TRUE(missing.done);
    EXPECT_FALSE(missing.complete);
    EXPECT_FALSE(missing.message.isEmpty());

    std::string corrupt = f.bytes;
    corrupt[corrupt.size() / 2] ^= 0x40;
    const auto path = test::scratchDir() / "bad.slabh";
    test::writeFile(path, corrupt);
    const Recorder bad = run(loader, QString::fromStdString(path.string()));
    EXPECT_FALSE(bad.complete);
    EXPECT_TRUE(bad.message.contains("checksum")) << bad.message.toStdString();
    EXPECT_TRUE(bad.message.contains("bad.slabh")) << bad.message.toStdString();

    const Recorder none = run(loader, "/nonexistent/file.slabh");
    EXPECT_FALSE(none.complete);
    EXPECT_TRUE(none.message.contains("nonexistent")) << none.message.toStdString();
}

// A cancel while the server holds the transfer half-way: the load ends at once, and nothing follows.
TEST(HierarchyLoader, CancelEndsTheLoad) {
    const Fixture& f = fixture();
    const qint64 half = qint64(f.bytes.size()) / 2;
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 65536, 5);
    server.pauseAt(half);
    HierarchyLoader loader;
    Recorder r;
    record(loader, r, &server);
    loader.load(server.url());
    spinUntil([&] { return server.pausedAt() || r.done; });
    ASSERT_TRUE(server.pausedAt());
    ASSERT_FALSE(r.done);
    loader.cancel();
    ASSERT_TRUE(r.done) << "finished comes from cancel() itself";
    EXPECT_FALSE(r.complete);
    EXPECT_EQ(r.message.toStdString(), "cancelled");
    EXPECT_FALSE(loader.isLoading());
    EXPECT_LE(r.levels.size(), levelsIn(half));
    loader.disconnect();
}

// Regression: a slot that cancels the load from inside levelReady (a user opening another file as the
// first level appears) used to crash the loader, which kept reading from the reader it had just dropped.
TEST(HierarchyLoader, CancelFromInsideLevelReady) {
    const Fixture& f = fixture();
    const auto path = test::scratchDir() / "h.slabh";
    test::writeFile(path, f.bytes);
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 1 << 20, 5); // all levels in one read
    for (const QString& source : {server.url(), QString::fromStdString(path.string())}) {
        HierarchyLoader loader;
        int levels = 0;
        bool done = false;
        QString message;
        QObject::connect(&loader, &HierarchyLoader::levelReady, [&](int, std::shared_ptr<const Volume>) {
            ++levels;
            loader.cancel();
        });
        QObject::connect(&loader, &HierarchyLoader::finished, [&](bool, const QString& m) {
            done = true;
            message = m;
        });
        loader.load(source);
        spinUntil([&] { return done; });
        EXPECT_TRUE(done);
        EXPECT_EQ(levels, 1) << source.toStdString();
        EXPECT_EQ(message.toStdString(), "cancelled");
    }
}

// A slot that cancels from inside boundaryReady (before any level): no level follows, from either source.
TEST(HierarchyLoader, CancelFromInsideBoundaryReady) {
    const Fixture& f = fixture();
    const auto path = test::scratchDir() / "h.slabh";
    test::writeFile(path, f.bytes);
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 1 << 20, 5); // all levels in one read
    for (const QString& source : {server.url(), QString::fromStdString(path.string())}) {
        HierarchyLoader loader;
        int surfaces = 0, levels = 0;
        bool done = false;
        QString message;
        QObject::connect(&loader, &HierarchyLoader::boundaryReady,
                         [&](std::shared_ptr<const BoundarySurface>) {
                             ++surfaces;
                             loader.cancel();
                         });
        QObject::connect(&loader, &HierarchyLoader::levelReady,
                         [&](int, std::shared_ptr<const Volume>) { ++levels; });
        QObject::connect(&loader, &HierarchyLoader::finished, [&](bool, const QString& m) {
            done = true;
            message = m;
        });
        loader.load(source);
        spinUntil([&] { return done; });
        // What the reader thread posted after the surface must be dropped too.
        spinUntil([] { return QThreadPool::globalInstance()->activeThreadCount() == 0; });
        QCoreApplication::processEvents(QEventLoop::AllEvents);
        EXPECT_TRUE(done);
        EXPECT_EQ(surfaces, 1) << source.toStdString();
        EXPECT_EQ(levels, 0) << source.toStdString();
        EXPECT_EQ(message.toStdString(), "cancelled");
    }
}

/// Threads of this process (Linux: /proc/self/task).
std::size_t threadCount() {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/task"))
        ++n;
    return n;
}

// Issue 10, faults survived: loads cancelled at each level and at 100 random moments, 50 from a file and 50
// over HTTP. First, from each source, one load cancelled from inside levelReady of each level in turn: the
// cancels mid-way (and the one with every level in but the load not yet ended) happen in every run, whatever
// the machine's speed. Then the 100 loads, each cancelled after a random delay drawn over the length of an
// uncancelled load (and a little past it) or, should that come first, at a level drawn for it, which bounds
// the load however slow the machine is; these assert only what holds for every interleaving. Every cancel
// gives one finished(false, "cancelled"), no level after it (not even one the reader thread had already
// posted), the levels before it in order and whole; a load that was not cancelled is complete; the same
// loader then loads everything, and no thread is left over.
TEST(HierarchyLoader, Issue10CancelAtOneHundredRandomMoments) {
    const Fixture& f = fixture();
    const std::size_t levels = f.hierarchy.levelCount();
    const auto path = test::scratchDir() / "h.slabh";
    test::writeFile(path, f.bytes);
    const QString file = QString::fromStdString(path.string());
    constexpr int kBytesPerTick = 65536, kTickMs = 2; // about 30 MB/s: a load of several ticks

    HierarchyLoader loader;
    struct Load {
        std::vector<int> levels;
        int finished = 0;
        bool complete = false;
        QString message;
        int levelsAfterCancel = 0;
        int othersAfterCancel = 0; // headerReady, boundaryReady, progress
        bool cancelled = false;
        qint64 nanoseconds = 0;
    };
    // One load of `source`, cancelled after `delayNs` (never when negative) or from inside levelReady of level
    // `atLevel` (never when negative), whichever comes first, unless it ended before.
    const auto runOnce = [&](const QString& source, qint64 delayNs, int atLevel) {
        Load r;
        QElapsedTimer timer;
        const auto a = QObject::connect(&loader, &HierarchyLoader::levelReady,
                                        [&](int k, std::shared_ptr<const Volume> v) {
                                            if (r.cancelled) ++r.levelsAfterCancel;
                                            EXPECT_EQ(v->pointCount(), f.hierarchy.levelCounts[levels - 1 - std::size_t(k)]);
                                            r.levels.push_back(k);
                                            if (k == atLevel && !r.cancelled) {
                                                r.cancelled = true;
                                                loader.cancel();
                                            }
                                        });
        const auto b = QObject::connect(&loader, &HierarchyLoader::finished, [&](bool complete, const QString& m) {
            ++r.finished;
            r.complete = complete;
            r.message = m;
            r.nanoseconds = timer.nsecsElapsed();
        });
        const auto c = QObject::connect(&loader, &HierarchyLoader::headerReady, [&](int, qint64) {
            if (r.cancelled) ++r.othersAfterCancel;
        });
        const auto d = QObject::connect(&loader, &HierarchyLoader::progress, [&](qint64, qint64) {
            if (r.cancelled) ++r.othersAfterCancel;
        });
        const auto e = QObject::connect(&loader, &HierarchyLoader::boundaryReady,
                                        [&](std::shared_ptr<const BoundarySurface>) {
                                            if (r.cancelled) ++r.othersAfterCancel;
                                        });
        timer.start();
        loader.load(source);
        while (r.finished == 0 && (delayNs < 0 || timer.nsecsElapsed() < delayNs) && timer.elapsed() < kWaitMs)
            QCoreApplication::processEvents(QEventLoop::AllEvents);
        if (r.finished == 0 && delayNs >= 0) {
            r.cancelled = true;
            loader.cancel();
        }
        // Whatever the reader thread posted before it saw the cancel is delivered now (and must be dropped);
        // a cancelled reply is disconnected from the loader, so nothing of it can come later.
        spinUntil([] { return QThreadPool::globalInstance()->activeThreadCount() == 0; });
        QCoreApplication::sendPostedEvents();
        QCoreApplication::processEvents(QEventLoop::AllEvents);
        for (const auto& connection : {a, b, c, d, e})
            QObject::disconnect(connection);
        return r;
    };
    const auto fullLoad = [&](const QString& source) {
        const Load r = runOnce(source, -1, -1);
        EXPECT_EQ(r.finished, 1);
        EXPECT_TRUE(r.complete) << r.message.toStdString();
        EXPECT_EQ(r.levels.size(), levels);
        return r.nanoseconds;
    };
    // What holds for every cancel, whenever it came.
    const auto expectClean = [&](const Load& r, const std::string& what) {
        ASSERT_EQ(r.finished, 1) << what;
        EXPECT_FALSE(loader.isLoading()) << what;
        EXPECT_EQ(r.levelsAfterCancel, 0) << what;
        EXPECT_EQ(r.othersAfterCancel, 0) << what;
        for (std::size_t k = 0; k < r.levels.size(); ++k)
            EXPECT_EQ(r.levels[k], int(k)) << what;
        if (r.cancelled) {
            EXPECT_FALSE(r.complete) << what;
            EXPECT_EQ(r.message.toStdString(), "cancelled") << what;
            EXPECT_LE(r.levels.size(), levels) << what;
        } else {
            EXPECT_TRUE(r.complete) << what << ": " << r.message.toStdString();
            EXPECT_EQ(r.levels.size(), levels) << what;
        }
    };

    // Uncancelled loads of each kind, the second (warm) one for the length; the threads they leave (Qt's
    // pool, the network manager's) are the baseline.
    qint64 fileNs = 0, httpNs = 0;
    for (int warm = 0; warm < 2; ++warm) {
        fileNs = fullLoad(file);
        LoopbackServer server(QByteArray::fromStdString(f.bytes), kBytesPerTick, kTickMs);
        httpNs = fullLoad(server.url());
    }
    const std::size_t threadsBefore = threadCount();

    // Cancelled at each level in turn: mid-way, and with every level in but the load not yet ended.
    for (const bool http : {false, true}) {
        for (std::size_t k = 0; k < levels; ++k) {
            std::unique_ptr<LoopbackServer> server;
            if (http) server = std::make_unique<LoopbackServer>(QByteArray::fromStdString(f.bytes), kBytesPerTick, kTickMs);
            const Load r = runOnce(http ? server->url() : file, -1, int(k));
            const std::string what = std::string(http ? "http" : "file") + ", cancelled at level " + std::to_string(k);
            expectClean(r, what);
            EXPECT_TRUE(r.cancelled) << what;
            EXPECT_EQ(r.levels.size(), k + 1) << what;
        }
    }

    std::mt19937 rng(10);
    int beforeAnyLevel = 0, midway = 0, allInNotEnded = 0, ended = 0;
    for (int i = 0; i < 100; ++i) {
        const bool http = i % 2 == 1;
        const qint64 span = (http ? httpNs : fileNs) * 5 / 4;
        // The first of each kind at once, before the event loop turns: before any level, whatever the timing.
        const qint64 delay = i < 2 ? 0 : qint64(rng() % std::uint32_t(std::max<qint64>(1, span / 1000))) * 1000;
        // The bound: a level in [0, levels), or none (a load that may end before its delay).
        const std::size_t bound = i < 2 ? levels : std::size_t(rng() % std::uint32_t(levels + 1));
        const int atLevel = bound < levels ? int(bound) : -1;
        std::unique_ptr<LoopbackServer> server;
        if (http) server = std::make_unique<LoopbackServer>(QByteArray::fromStdString(f.bytes), kBytesPerTick, kTickMs);
        const Load r = runOnce(http ? server->url() : file, delay, atLevel);
        const std::string what = std::string(http ? "http" : "file") + " run " + std::to_string(i) + ", " +
                                 std::to_string(delay / 1000) + " us, level " + std::to_string(atLevel);
        expectClean(r, what);
        if (atLevel >= 0) {
            EXPECT_TRUE(r.cancelled) << what;
            EXPECT_LE(r.levels.size(), bound + 1) << what;
        }
        if (r.cancelled) (r.levels.empty() ? beforeAnyLevel : r.levels.size() == levels ? allInNotEnded : midway) += 1;
        else ++ended;
    }
    std::printf("  100 cancels (file %.1f ms, http %.1f ms a load): %d before any level, %d midway, %d with every "
                "level in but not yet ended, %d after the end; %zu threads before\n",
                double(fileNs) / 1e6, double(httpNs) / 1e6, beforeAnyLevel, midway, allInNotEnded, ended, threadsBefore);
    EXPECT_GE(beforeAnyLevel, 2);

    // The loader still works, and nothing of the cancelled loads runs on.
    fullLoad(file);
    {
        LoopbackServer server(QByteArray::fromStdString(f.bytes), kBytesPerTick, kTickMs);
        fullLoad(server.url());
    }
    // Qt's pool may retire an idle thread meanwhile, never add one.
    EXPECT_LE(threadCount(), threadsBefore) << "no stray thread";
    std::printf("  %zu threads after\n", threadCount());
}

} // namespace
} // namespace slabcast

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
