// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace slabcast {

/// A fixed set of worker threads with work stealing, for the slab pipeline's tasks (a few hundred per
/// frame, each a slicing step or a slab's meshing: coarse enough that a mutex per queue costs nothing).
///
/// Each worker owns a deque. A task submitted from a worker goes to the front of that worker's deque and
/// the worker takes from the front (newest first: the half it just split is still in cache); an idle
/// worker steals from the back of the others' deques (oldest first: the biggest pieces). Tasks submitted
/// from other threads are dealt round robin. Idle workers sleep on a condition variable: no busy waiting.
/// Tasks must not throw (wrap them); the pool does not track completion, callers count their own tasks.
class WorkerPool {
  public:
    /// Starts `threads` workers; 0 means std::thread::hardware_concurrency() (at least 1).
    /// Throws RangeError for a count outside [0, 256].
    explicit WorkerPool(int threads = 0);
    /// Runs every task still queued, then joins the workers.
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    int threadCount() const { return static_cast<int>(m_workers.size()); }

    /// Queues `task` to run on one of the workers. Thread-safe.
    void submit(std::function<void()> task);

    /// Runs body(i) for every i in [0, count) on the workers and returns when all are done; the first
    /// exception a body throws is rethrown after every body has finished. Called from one of this pool's
    /// own workers it runs the bodies inline (blocking a worker could starve the pool).
    void parallelFor(std::size_t count, const std::function<void(std::size_t)>& body);

    /// Blocks until no task is queued or running (a task's last instructions included). Must not be called
    /// from a worker.
    void waitIdle();

    /// Tasks queued and not yet started, plus tasks running now; 0 when the pool is idle.
    std::size_t busy() const { return m_busy.load(); }

    /// True when the calling thread is one of this pool's workers.
    bool isWorkerThread() const;

  private:
    struct Queue {
        std::mutex mutex;
        std::deque<std::function<void()>> tasks;
    };

    void workerLoop(std::size_t self);
    bool tryTake(std::size_t self, std::function<void()>& task);

    std::vector<std::unique_ptr<Queue>> m_queues;
    std::vector<std::thread> m_workers;
    std::mutex m_sleepMutex;
    std::condition_variable m_wake;
    std::condition_variable m_idle;
    std::atomic<std::size_t> m_queued{0}; ///< tasks in the deques
    std::atomic<std::size_t> m_busy{0};   ///< queued + running
    std::atomic<std::size_t> m_nextQueue{0};
    bool m_stop = false; ///< guarded by m_sleepMutex
};

} // namespace slabcast
