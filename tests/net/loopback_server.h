// SPDX-License-Identifier: BSD-3-Clause
// A loopback HTTP server for the progressive-loading tests and benchmarks.
#pragma once

#include <QByteArray>
#include <QHostAddress>
#include <QObject>
#include <QString>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTimer>

#include <algorithm>

namespace slabcast::test {

// Serves one byte string over HTTP/1.1 with a Content-Length, `bytesPerTick` every `tickMs`, and
// optionally stops at `stopAt` bytes: closing the connection once those bytes are all handed to the system
// (cut: the client gets exactly `stopAt` bytes, however slowly it reads) or keeping it open silently (stall).
//
// pauseAt(n) holds the body at byte n until release(): a test that waits for pausedAt() knows exactly which
// bytes the client can have, whatever the speed of either side, so an order such as "the coarsest level
// arrived before byte n was sent" is an event to wait for, not a race against the server's pace.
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
    /// Body bytes handed to the socket so far.
    qint64 sent() const { return m_sent; }

    /// Holds the body at byte `byte` (at least sent()) until release().
    void pauseAt(qint64 byte) { m_pauseAt = std::max(byte, m_sent); }
    /// True once the body is held at the pause and every byte before it has left the socket's buffer.
    bool pausedAt() const {
        return m_pauseAt >= 0 && m_sent == m_pauseAt && m_socket && m_socket->bytesToWrite() == 0;
    }
    /// Resumes sending after pauseAt().
    void release() {
        m_pauseAt = -1;
        if (m_started && !m_timer.isActive() && m_sent < m_body.size() && !stopped()) m_timer.start();
    }

  private:
    bool stopped() const { return m_stop != Stop::None && m_sent >= m_stopAt; }
    void tick() {
        qint64 end = std::min<qint64>(m_sent + m_perTick, m_body.size());
        if (m_stop != Stop::None) end = std::min(end, m_stopAt);
        if (m_pauseAt >= 0) end = std::min(end, m_pauseAt);
        if (end > m_sent) {
            m_socket->write(m_body.constData() + m_sent, end - m_sent);
            m_sent = end;
        }
        if (m_sent == m_body.size() && m_stop == Stop::None) {
            m_timer.stop();
            m_socket->disconnectFromHost(); // sends what is buffered first
        } else if (stopped()) {
            // A cut waits (tick by tick) until the socket has handed every byte to the system: abort()
            // discards what is still buffered, and the client would get a number of bytes that depends on
            // how fast it read.
            if (m_stop == Stop::Stall) {
                m_timer.stop();
            } else if (m_socket->bytesToWrite() == 0) {
                m_timer.stop();
                m_socket->abort();
            }
        } else if (m_pauseAt >= 0 && m_sent == m_pauseAt) {
            m_timer.stop(); // release() restarts it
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
    qint64 m_pauseAt = -1;
    bool m_started = false;
};

} // namespace slabcast::test
