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
#include <QTimer>

#include <gtest/gtest.h>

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

} // namespace
} // namespace slabcast

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
