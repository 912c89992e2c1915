// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/worker_pool.h"

#include "data/error.h"

#include <atomic>
#include <exception>
#include <string>

namespace slabcast {
namespace {

// Which pool and queue the current thread works for, so that a worker's submissions stay local.
struct WorkerIdentity {
    const WorkerPool* pool = nullptr;
    std::size_t queue = 0;
};
thread_local WorkerIdentity t_identity;

} // namespace

WorkerPool::WorkerPool(int threads) {
    if (threads < 0 || threads > 256)
        throw RangeError("worker thread count " + std::to_string(threads) + " outside [0, 256]");
    std::size_t n = threads > 0 ? std::size_t(threads) : std::size_t(std::thread::hardware_concurrency());
    if (n == 0) n = 1;
    for (std::size_t i = 0; i < n; ++i)
        m_queues.push_back(std::make_unique<Queue>());
    m_workers.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
        m_workers.emplace_back([this, i] { workerLoop(i); });
}

WorkerPool::~WorkerPool() {
    {
        std::lock_guard lock(m_sleepMutex);
        m_stop = true;
    }
    m_wake.notify_all();
    for (std::thread& t : m_workers)
        t.join();
}

bool WorkerPool::isWorkerThread() const {
    return t_identity.pool == this;
}

void WorkerPool::submit(std::function<void()> task) {
    const bool local = isWorkerThread();
    const std::size_t q = local ? t_identity.queue : m_nextQueue.fetch_add(1) % m_queues.size();
    m_busy.fetch_add(1);
    {
        std::lock_guard lock(m_queues[q]->mutex);
        if (local)
            m_queues[q]->tasks.push_front(std::move(task));
        else
            m_queues[q]->tasks.push_back(std::move(task));
        m_queued.fetch_add(1); // under the queue's lock, so that it never lags behind a take
    }
    // Taking the sleep mutex orders this against a worker that has just seen m_queued == 0 and is about
    // to wait: it either sees the new count or is already waiting and gets the notification.
    { std::lock_guard lock(m_sleepMutex); }
    m_wake.notify_one();
}

void WorkerPool::waitIdle() {
    std::unique_lock lock(m_sleepMutex);
    m_idle.wait(lock, [&] { return m_busy.load() == 0; });
}

void WorkerPool::parallelFor(std::size_t count, const std::function<void(std::size_t)>& body) {
    if (count == 0) return;
    if (isWorkerThread() || count == 1) {
        for (std::size_t i = 0; i < count; ++i)
            body(i);
        return;
    }
    // One task per worker, each taking the next index until none is left: a submission (a lock, a queue
    // entry, a wake-up) per index cost the CPU compositor, which runs a parallelFor over 256 tiles per slab,
    // as much as compositing itself (per vertex, halos 100K at 1024x1024). Shared, so that a task still
    // unlocking the mutex after the last decrement never touches a dead stack.
    struct State {
        std::atomic<std::size_t> next{0};
        std::mutex mutex;
        std::condition_variable done;
        std::size_t running = 0;
        std::exception_ptr error;
    };
    const auto state = std::make_shared<State>();
    const std::size_t tasks = std::min(count, std::size_t(threadCount()));
    state->running = tasks;
    for (std::size_t t = 0; t < tasks; ++t) {
        submit([state, &body, count] {
            std::exception_ptr e;
            for (std::size_t i; (i = state->next.fetch_add(1, std::memory_order_relaxed)) < count;) {
                try {
                    body(i);
                } catch (...) {
                    if (!e) e = std::current_exception(); // every body still runs, as documented
                }
            }
            std::lock_guard lock(state->mutex);
            if (e && !state->error) state->error = e;
            if (--state->running == 0) state->done.notify_all();
        });
    }
    std::unique_lock lock(state->mutex);
    state->done.wait(lock, [&] { return state->running == 0; });
    if (state->error) std::rethrow_exception(state->error);
}

bool WorkerPool::tryTake(std::size_t self, std::function<void()>& task) {
    {
        Queue& own = *m_queues[self];
        std::lock_guard lock(own.mutex);
        if (!own.tasks.empty()) {
            task = std::move(own.tasks.front());
            own.tasks.pop_front();
            m_queued.fetch_sub(1);
            return true;
        }
    }
    for (std::size_t k = 1; k < m_queues.size(); ++k) {
        Queue& other = *m_queues[(self + k) % m_queues.size()];
        std::lock_guard lock(other.mutex);
        if (!other.tasks.empty()) {
            task = std::move(other.tasks.back());
            other.tasks.pop_back();
            m_queued.fetch_sub(1);
            return true;
        }
    }
    return false;
}

void WorkerPool::workerLoop(std::size_t self) {
    t_identity = {this, self};
    std::function<void()> task;
    while (true) {
        if (tryTake(self, task)) {
            task();
            task = nullptr; // release captures before counting the task as done
            if (m_busy.fetch_sub(1) == 1) {
                std::lock_guard lock(m_sleepMutex);
                m_idle.notify_all();
            }
            continue;
        }
        std::unique_lock lock(m_sleepMutex);
        m_wake.wait(lock, [&] { return m_stop || m_queued.load() > 0; });
        if (m_stop && m_queued.load() == 0) return;
    }
}

} // namespace slabcast
