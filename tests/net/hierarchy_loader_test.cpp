// SPDX-License-Identifier: BSD-3-Clause
// Progressive loading of .slabh files from disk and over HTTP from a loopback server that throttles, cuts or
// stalls the transfer.
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "net/hierarchy_loader.h"
#include "loopback_server.h"
#include "test_support.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QThreadPool>
#include <QTimer>

#include <gtest/gtest.h>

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

struct Recorder {
    std::vector<int> levels;
    std::vector<std::size_t> points;
    std::vector<qint64> serverSentAtLevel;
    bool done = false, complete = false;
    QString message;
};

Recorder run(HierarchyLoader& loader, const QString& source, const LoopbackServer* server = nullptr,
             int timeoutMs = 60000) {
    Recorder r;
    QObject::connect(&loader, &HierarchyLoader::levelReady, [&](int k, std::shared_ptr<const Volume> v) {
        r.levels.push_back(k);
        r.points.push_back(v->pointCount());
        r.serverSentAtLevel.push_back(server ? server->sent() : 0);
    });
    QObject::connect(&loader, &HierarchyLoader::finished, [&](bool complete, const QString& message) {
        r.done = true;
        r.complete = complete;
        r.message = message;
    });
    loader.load(source);
    QElapsedTimer timer;
    timer.start();
    while (!r.done && timer.elapsed() < timeoutMs)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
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

TEST(HierarchyLoader, FirstLevelBeforeTheTransferEndsAt1MBPerSecond) {
    const Fixture& f = fixture();
    // 16 KiB every 16 ms: 1 MB/s.
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 16384, 16);
    HierarchyLoader loader;
    const Recorder r = run(loader, server.url(), &server);
    ASSERT_TRUE(r.done);
    EXPECT_TRUE(r.complete) << r.message.toStdString();
    ASSERT_EQ(r.levels.size(), f.hierarchy.levelCount());
    std::printf("  %zu bytes; coarsest level usable after %lld bytes had been sent\n", f.bytes.size(),
                static_cast<long long>(r.serverSentAtLevel[0]));
    EXPECT_LT(r.serverSentAtLevel[0], qint64(f.bytes.size()) / 4);
    EXPECT_LT(r.serverSentAtLevel[r.levels.size() - 2], qint64(f.bytes.size()));
}

TEST(HierarchyLoader, CutTransferKeepsTheCompleteLevels) {
    const Fixture& f = fixture();
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 65536, 5, LoopbackServer::Stop::Cut,
                          qint64(f.bytes.size()) * 6 / 10);
    HierarchyLoader loader;
    const Recorder r = run(loader, server.url(), &server);
    ASSERT_TRUE(r.done);
    EXPECT_FALSE(r.complete);
    EXPECT_GE(r.levels.size(), 1u);
    EXPECT_LT(r.levels.size(), f.hierarchy.levelCount());
    EXPECT_TRUE(r.message.contains("missing")) << r.message.toStdString();
}

TEST(HierarchyLoader, StalledServerTimesOut) {
    const Fixture& f = fixture();
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 65536, 5, LoopbackServer::Stop::Stall,
                          qint64(f.bytes.size()) / 3);
    HierarchyLoader loader;
    loader.setStallTimeout(500);
    QElapsedTimer t;
    t.start();
    const Recorder r = run(loader, server.url(), &server, 20000);
    ASSERT_TRUE(r.done) << "the stall must end the load";
    EXPECT_FALSE(r.complete);
    EXPECT_FALSE(r.message.isEmpty());
    EXPECT_LT(t.elapsed(), 15000);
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

TEST(HierarchyLoader, CancelEndsTheLoad) {
    const Fixture& f = fixture();
    LoopbackServer server(QByteArray::fromStdString(f.bytes), 4096, 20);
    HierarchyLoader loader;
    QTimer::singleShot(150, &loader, [&] { loader.cancel(); });
    const Recorder r = run(loader, server.url(), &server, 10000);
    ASSERT_TRUE(r.done);
    EXPECT_FALSE(r.complete);
    EXPECT_EQ(r.message.toStdString(), "cancelled");
    EXPECT_FALSE(loader.isLoading());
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
        QElapsedTimer timer;
        timer.start();
        while (!done && timer.elapsed() < 20000)
            QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
        EXPECT_TRUE(done);
        EXPECT_EQ(levels, 1) << source.toStdString();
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

/// Turns the event loop until `done()` or `timeoutMs`.
template <typename Done>
void spinUntil(Done&& done, int timeoutMs = 20000) {
    QElapsedTimer timer;
    timer.start();
    while (!done() && timer.elapsed() < timeoutMs)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
}

// Issue 10, faults survived: a load cancelled at 100 random moments, 50 from a file and 50 over HTTP, the
// delays drawn over the whole length of an uncancelled load (and a little past it). Every cancel gives one
// finished(false, "cancelled"), no level after it (not even one the reader thread had already posted), the
// levels before it in order and whole; the same loader then loads everything, and no thread is left over.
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
        int othersAfterCancel = 0; // headerReady, progress
        bool cancelled = false;
        qint64 nanoseconds = 0;
    };
    // One load of `source`, cancelled after `delayNs` (never when negative) unless it ended before.
    const auto runOnce = [&](const QString& source, qint64 delayNs) {
        Load r;
        QElapsedTimer timer;
        const auto a = QObject::connect(&loader, &HierarchyLoader::levelReady,
                                        [&](int k, std::shared_ptr<const Volume> v) {
                                            if (r.cancelled) ++r.levelsAfterCancel;
                                            EXPECT_EQ(v->pointCount(), f.hierarchy.levelCounts[levels - 1 - std::size_t(k)]);
                                            r.levels.push_back(k);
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
        timer.start();
        loader.load(source);
        while (r.finished == 0 && (delayNs < 0 || timer.nsecsElapsed() < delayNs) && timer.elapsed() < 20000)
            QCoreApplication::processEvents(QEventLoop::AllEvents);
        if (r.finished == 0 && delayNs >= 0) {
            r.cancelled = true;
            loader.cancel();
        }
        // Whatever the reader thread or the socket still had in flight comes now, or never.
        spinUntil([] { return QThreadPool::globalInstance()->activeThreadCount() == 0; });
        QElapsedTimer settle;
        settle.start();
        while (settle.elapsed() < 20)
            QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
        for (const auto& connection : {a, b, c, d})
            QObject::disconnect(connection);
        return r;
    };
    const auto fullLoad = [&](const QString& source) {
        const Load r = runOnce(source, -1);
        EXPECT_EQ(r.finished, 1);
        EXPECT_TRUE(r.complete) << r.message.toStdString();
        EXPECT_EQ(r.levels.size(), levels);
        return r.nanoseconds;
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

    std::mt19937 rng(10);
    int midway = 0, beforeAnyLevel = 0, allInNotEnded = 0, ended = 0;
    for (int i = 0; i < 100; ++i) {
        const bool http = i % 2 == 1;
        const qint64 span = (http ? httpNs : fileNs) * 5 / 4;
        // The first of each kind at once, before the event loop turns: before any level, whatever the timing.
        const qint64 delay = i < 2 ? 0 : qint64(rng() % std::uint32_t(std::max<qint64>(1, span / 1000))) * 1000;
        std::unique_ptr<LoopbackServer> server;
        if (http) server = std::make_unique<LoopbackServer>(QByteArray::fromStdString(f.bytes), kBytesPerTick, kTickMs);
        const Load r = runOnce(http ? server->url() : file, delay);
        const std::string what = std::string(http ? "http" : "file") + " run " + std::to_string(i) + ", " +
                                 std::to_string(delay / 1000) + " us";
        ASSERT_EQ(r.finished, 1) << what;
        EXPECT_FALSE(loader.isLoading()) << what;
        EXPECT_EQ(r.levelsAfterCancel, 0) << what;
        EXPECT_EQ(r.othersAfterCancel, 0) << what;
        for (std::size_t k = 0; k < r.levels.size(); ++k)
            EXPECT_EQ(r.levels[k], int(k)) << what;
        if (r.cancelled) {
            EXPECT_FALSE(r.complete) << what;
            EXPECT_EQ(r.message.toStdString(), "cancelled") << what;
            // Every level may be in while the load has not ended yet (HTTP: the reply's end is still to come);
            // the cancel then stands, and the levels stay valid.
            EXPECT_LE(r.levels.size(), levels) << what;
            (r.levels.empty() ? beforeAnyLevel : r.levels.size() == levels ? allInNotEnded : midway) += 1;
        } else {
            EXPECT_TRUE(r.complete) << what << ": " << r.message.toStdString();
            EXPECT_EQ(r.levels.size(), levels) << what;
            ++ended;
        }
    }
    std::printf("  100 cancels (file %.1f ms, http %.1f ms a load): %d before any level, %d midway, %d with every "
                "level in but not yet ended, %d after the end; %zu threads before\n",
                double(fileNs) / 1e6, double(httpNs) / 1e6, beforeAnyLevel, midway, allInNotEnded, ended, threadsBefore);
    EXPECT_GE(beforeAnyLevel, 2);
    EXPECT_GE(midway, 10); // the random moments do reach into the load (as cancel_test, not a timing bound)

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
