// A fixed pool of worker threads shared by concurrent queries. run() splits a
// job into tasks; the calling thread works on its own job too, so a pool of
// size 1 runs everything on the caller. Thread-safe.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace roadmap {

// The number of threads a request for `threads` means: 0 (or less) is every core.
int resolveThreads(int threads);

class ThreadPool {
 public:
  explicit ThreadPool(int threads);  // resolveThreads(threads) in all, the caller included
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Calls fn(i) for every i in [0, tasks), in any order and on any thread; returns when all are done.
  void run(size_t tasks, const std::function<void(size_t)>& fn);

 private:
  struct Job;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::shared_ptr<Job>> jobs_;
  bool stop_ = false;
  void work();
};

// Runs fn(i) for every i in [0, tasks) on the pool, or on the calling thread if pool is null.
inline void runTasks(ThreadPool* pool, size_t tasks, const std::function<void(size_t)>& fn) {
  if (pool)
    pool->run(tasks, fn);
  else
    for (size_t i = 0; i < tasks; ++i) fn(i);
}

}  // namespace roadmap
