#include "roadmap/util/thread_pool.h"

#include <algorithm>
#include <atomic>

namespace roadmap {

struct ThreadPool::Job {
  size_t tasks = 0;
  std::function<void(size_t)> fn;
  std::atomic<size_t> next{0};
  std::atomic<size_t> done{0};
  std::mutex mu;
  std::condition_variable finished;
  // Runs tasks until none is left; returns true if this call finished the job.
  bool drain() {
    size_t mine = 0;
    for (size_t i; (i = next.fetch_add(1)) < tasks;) {
      fn(i);
      ++mine;
    }
    if (mine == 0) return false;
    if (done.fetch_add(mine) + mine == tasks) {
      std::lock_guard<std::mutex> lock(mu);
      finished.notify_all();
      return true;
    }
    return false;
  }
};

int resolveThreads(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

ThreadPool::ThreadPool(int threads) {
  threads = resolveThreads(threads);
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::work() {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
      if (stop_) return;
      job = jobs_.front();
      if (job->next.load() >= job->tasks) {  // fully handed out: retire it
        jobs_.pop_front();
        continue;
      }
    }
    job->drain();
  }
}

void ThreadPool::run(size_t tasks, const std::function<void(size_t)>& fn) {
  if (tasks == 0) return;
  auto job = std::make_shared<Job>();
  job->tasks = tasks;
  job->fn = fn;
  if (!workers_.empty() && tasks > 1) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      jobs_.push_back(job);
    }
    cv_.notify_all();
  }
  job->drain();
  std::unique_lock<std::mutex> lock(job->mu);
  job->finished.wait(lock, [&] { return job->done.load() == job->tasks; });
  // Remove it if no worker has retired it yet.
  std::lock_guard<std::mutex> qlock(mu_);
  auto it = std::find(jobs_.begin(), jobs_.end(), job);
  if (it != jobs_.end()) jobs_.erase(it);
}

}  // namespace roadmap
