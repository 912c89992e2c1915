// SPDX-License-Identifier: BSD-3-Clause
#include "net/hierarchy_loader.h"

#include "data/error.h"
#include "hierarchy/hierarchy_file.h"

#include <QFile>
#include <QNetworkAccessManager>
#include <QNetworkReply>
#include <QNetworkRequest>
#include <QPointer>
#include <QThread>
#include <QUrl>
#include <QtConcurrent/QtConcurrentRun>

#include <atomic>
#include <vector>

namespace slabcast {

HierarchyLoader::HierarchyLoader(QObject* parent) : QObject(parent) {
    qRegisterMetaType<std::shared_ptr<const slabcast::Volume>>();
    qRegisterMetaType<std::shared_ptr<const slabcast::BoundarySurface>>();
}

HierarchyLoader::~HierarchyLoader() {
    if (m_cancelFile) m_cancelFile->store(true);
    if (m_reply) m_reply->abort();
    // The reader thread posts to this object: it must be gone before the object is (a cancelled read stops
    // at its next chunk).
    m_fileTask.waitForFinished();
}

void HierarchyLoader::load(const QString& pathOrUrl) {
    if (m_loading) cancel();
    m_loading = true;
    m_headerSent = false;
    m_boundarySent = false;
    ++m_generation;
    const QUrl url(pathOrUrl);
    if (url.scheme() == "http" || url.scheme() == "https")
        loadUrl(pathOrUrl);
    else
        loadFile(url.isLocalFile() ? url.toLocalFile() : pathOrUrl);
}

void HierarchyLoader::cancel() {
    if (!m_loading) return;
    if (m_cancelFile) m_cancelFile->store(true);
    if (m_reply) {
        QNetworkReply* reply = m_reply;
        m_reply = nullptr;
        reply->disconnect(this);
        reply->abort();
        reply->deleteLater();
    }
    ++m_generation;
    end(false, QStringLiteral("cancelled"));
}

void HierarchyLoader::end(bool complete, const QString& message) {
    m_loading = false;
    m_reader.reset();
    Q_EMIT finished(complete, message);
}

// A slot may cancel or start another load while it receives a signal: take what is needed first, and stop
// emitting as soon as the load has changed.
void HierarchyLoader::emitNewLevels(std::size_t before) {
    const quint64 generation = m_generation;
    std::vector<std::shared_ptr<const Volume>> fresh;
    for (std::size_t b = before; b < m_reader->levelsComplete(); ++b)
        fresh.push_back(m_reader->level(b));
    const std::shared_ptr<const BoundarySurface> surface = m_boundarySent ? nullptr : m_reader->boundary();
    if (!m_headerSent && m_reader->hasHeader()) {
        m_headerSent = true;
        Q_EMIT headerReady(int(m_reader->header().levelCount()), qint64(m_reader->header().totalBytes()));
        if (m_generation != generation) return;
    }
    if (surface) {
        m_boundarySent = true;
        Q_EMIT boundaryReady(surface);
        if (m_generation != generation) return;
    }
    for (std::size_t k = 0; k < fresh.size(); ++k) {
        Q_EMIT levelReady(int(before + k), fresh[k]);
        if (m_generation != generation) return;
    }
}

// A file is read on a worker thread in chunks; every level (and the end) comes back to this thread as a
// queued call, unless the load was cancelled or superseded meanwhile.
void HierarchyLoader::loadFile(const QString& path) {
    // A previous read (cancelled by load()) stops at its next chunk; wait for it so that no reader of a
    // superseded load outlives this object.
    if (m_cancelFile) m_cancelFile->store(true);
    m_fileTask.waitForFinished();
    auto cancelled = std::make_shared<std::atomic<bool>>(false);
    m_cancelFile = cancelled;
    const quint64 generation = m_generation;
    QPointer<HierarchyLoader> self(this);
    const auto post = [self, generation](auto f) {
        QMetaObject::invokeMethod(
            self.data(),
            [self, generation, f] {
                if (self && self->m_generation == generation) f(*self);
            },
            Qt::QueuedConnection);
    };
    m_fileTask = QtConcurrent::run([path, cancelled, post] {
        QFile file(path);
        if (!file.open(QIODevice::ReadOnly)) {
            const QString error = path + ": cannot open it: " + file.errorString();
            post([error](HierarchyLoader& l) { l.end(false, error); });
            return;
        }
        const qint64 total = file.size();
        HierarchyStreamReader reader(path.toStdString(), std::uint64_t(total));
        std::vector<char> chunk(std::size_t{1} << 20);
        bool headerSent = false, boundarySent = false;
        try {
            while (!cancelled->load()) {
                const qint64 got = file.read(chunk.data(), qint64(chunk.size()));
                if (got <= 0) break;
                const std::size_t before = reader.levelsComplete();
                reader.feed({reinterpret_cast<const std::byte*>(chunk.data()), std::size_t(got)});
                if (!headerSent && reader.hasHeader()) {
                    headerSent = true;
                    const int levels = int(reader.header().levelCount());
                    const qint64 bytes = qint64(reader.header().totalBytes());
                    post([levels, bytes](HierarchyLoader& l) { Q_EMIT l.headerReady(levels, bytes); });
                }
                if (!boundarySent && reader.hasBoundary()) {
                    boundarySent = true;
                    auto surface = reader.boundary();
                    post([surface](HierarchyLoader& l) { Q_EMIT l.boundaryReady(surface); });
                }
                for (std::size_t b = before; b < reader.levelsComplete(); ++b) {
                    auto level = reader.level(b);
                    post([b, level](HierarchyLoader& l) { Q_EMIT l.levelReady(int(b), level); });
                }
                const qint64 received = qint64(reader.bytesConsumed());
                post([received, total](HierarchyLoader& l) { Q_EMIT l.progress(received, total); });
            }
            if (cancelled->load()) return; // cancel() has reported it
            const QString warning = QString::fromStdString(reader.finish());
            const bool complete = reader.complete();
            post([complete, warning](HierarchyLoader& l) { l.end(complete, warning); });
        } catch (const std::exception& e) {
            const QString error = QString::fromUtf8(e.what());
            post([error](HierarchyLoader& l) { l.end(false, error); });
        }
    });
}

void HierarchyLoader::loadUrl(const QString& url) {
    if (!m_network) m_network = new QNetworkAccessManager(this);
    QNetworkRequest request{QUrl(url)};
    request.setTransferTimeout(m_stallTimeoutMs);
    request.setAttribute(QNetworkRequest::RedirectPolicyAttribute, QNetworkRequest::NoLessSafeRedirectPolicy);
    m_reply = m_network->get(request);
    m_reader = std::make_unique<HierarchyStreamReader>(url.toStdString());
    connect(m_reply, &QNetworkReply::readyRead, this, &HierarchyLoader::onNetworkData);
    connect(m_reply, &QNetworkReply::finished, this, &HierarchyLoader::onNetworkFinished);
    connect(m_reply, &QNetworkReply::downloadProgress, this,
            [this](qint64 received, qint64 total) { Q_EMIT progress(received, total); });
}

void HierarchyLoader::onNetworkData() {
    if (!m_reply || !m_reader || !m_reply->isOpen()) return;
    const QByteArray bytes = m_reply->readAll();
    try {
        const std::size_t before = m_reader->levelsComplete();
        m_reader->feed({reinterpret_cast<const std::byte*>(bytes.constData()), std::size_t(bytes.size())});
        emitNewLevels(before);
    } catch (const std::exception& e) {
        QNetworkReply* reply = m_reply;
        m_reply = nullptr;
        reply->disconnect(this);
        reply->abort();
        reply->deleteLater();
        end(false, QString::fromUtf8(e.what()));
    }
}

void HierarchyLoader::onNetworkFinished() {
    if (!m_reply) return;
    onNetworkData(); // the last bytes
    if (!m_reply) return; // they were bad: reported
    QNetworkReply* reply = m_reply;
    m_reply = nullptr;
    reply->deleteLater();
    const QString source = reply->url().toString();
    std::string warning;
    try {
        warning = m_reader->finish();
    } catch (const std::exception& e) {
        const QString transfer = reply->error() != QNetworkReply::NoError ? " (" + reply->errorString() + ")" : "";
        end(false, QString::fromUtf8(e.what()) + transfer);
        return;
    }
    if (reply->error() != QNetworkReply::NoError) {
        // Cut or stalled part-way: the complete levels stay usable; say what is missing and why.
        end(false, source + ": " + reply->errorString() + "; " + QString::fromStdString(warning));
        return;
    }
    end(m_reader->complete(), QString::fromStdString(warning));
}

} // namespace slabcast
