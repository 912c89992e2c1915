// SPDX-License-Identifier: BSD-3-Clause
// Progressive loading of .slabh files from disk and over HTTP from a loopback server that throttles, cuts or
// stalls the transfer.
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "net/hierarchy_loader.h"
#include "test_support.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTimer>

#include <gtest/gtest.h>

namespace slabcast {
namespace {

// Serves one byte string over HTTP/1.1 with a Content-Length, `bytesPerTick` every `tickMs`, and
// optionally stops at `stopAt` bytes: closing the connection (cut) or keeping it open silently (stall).
class LoopbackServer : public QObject {
  public:
    enum class Stop { None, Cut, Stall };
    LoopbackServer(QByteArray body, int bytesPerTick, int tickMs, Stop stop = Stop::None, qint64 stopAt = 0)
        : m_body(std::move(body)), m_perTick(bytesPerTick), m_stop(stop), m_stopAt(stopAt) {
        m_server.listen(QHostAddress::LocalHost);
        connect(&m_server, &QTcpServer::newConnection, this, [this] {
            m_socket = m_server.nextPendingConnection();
            connect(m_socket, &QTcpSocket::readyRead, this, [this] {
                m_request += m_socket->readAll();
                if (!m_request.contains("\r\n\r\n") || m_started) return;
                m_started = true;
                if (m_request.startsWith("GET /missing")) {
                    m_socket->write("HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
                    m_socket->disconnectFromHost();
                    return;
                }
                m_socket->write("HTTP/1.1 200 OK\r\nContent-Type: application/octet-stream\r\nContent-Length: " +
                                QByteArray::number(m_body.size()) + "\r\nConnection: close\r\n\r\n");
                m_timer.start();
            });
        });
        m_timer.setInterval(tickMs);
        connect(&m_timer, &QTimer::timeout, this, [this] { tick(); });
    }
    QString url(const QString& path = "/h.slabh") const {
        return QString("http://127.0.0.1:%1%2").arg(m_server.serverPort()).arg(path);
    }
    qint64 sent() const { return m_sent; }

  private:
    void tick() {
        qint64 end = std::min<qint64>(m_sent + m_perTick, m_body.size());
        if (m_stop != Stop::None) end = std::min(end, m_stopAt);
        if (end > m_sent) {
            m_socket->write(m_body.constData() + m_sent, end - m_sent);
            m_sent = end;
        }
        if (m_sent == m_body.size() || (m_stop != Stop::None && m_sent >= m_stopAt)) {
            m_timer.stop();
            if (m_stop == Stop::Cut) m_socket->abort();
            else if (m_stop == Stop::None) m_socket->disconnectFromHost();
        }
    }

    QTcpServer m_server;
    QTcpSocket* m_socket = nullptr;
    QTimer m_timer;
    QByteArray m_body, m_request;
    int m_perTick;
    Stop m_stop;
    qint64 m_stopAt;
    qint64 m_sent = 0;
    bool m_started = false;
};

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

} // namespace
} // namespace slabcast

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
