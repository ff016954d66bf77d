#include "roadmap/server/admission.h"

#include <algorithm>
#include <sstream>

namespace roadmap::server {
namespace {
const std::vector<double> kWaitBuckets = {0.001, 0.005, 0.01, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60};
}

Admission::Admission(int max_in_flight, int max_queue, std::chrono::milliseconds queue_timeout)
    : max_in_flight_(max_in_flight),
      max_queue_(max_queue),
      queue_timeout_(queue_timeout),
      wait_counts_(kWaitBuckets.size(), 0) {}

Admission::Outcome Admission::acquire(double* waited_s, const Deadline& bound) {
  using Clock = std::chrono::steady_clock;
  *waited_s = 0;
  std::unique_lock<std::mutex> lock(mu_);
  if (in_flight_ < max_in_flight_ && queue_.empty()) {
    ++in_flight_;
    observeWait(0);
    return Outcome::admitted;
  }
  if (static_cast<long>(queue_.size()) >= max_queue_) {
    ++refused_full_;
    return Outcome::queue_full;
  }
  Waiter me;
  auto it = queue_.insert(queue_.end(), &me);
  const auto start = Clock::now();
  const auto until = start + queue_timeout_;
  // In slices, so that a waiter whose bound expires (its client gone) leaves the queue within one.
  constexpr auto kSlice = std::chrono::milliseconds(20);
  bool gave_up = false;
  while (!me.admitted && Clock::now() < until) {
    if (bound.expired()) {
      gave_up = true;
      break;
    }
    me.cv.wait_until(lock, std::min(until, Clock::now() + kSlice), [&] { return me.admitted; });
  }
  *waited_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (!me.admitted) {
    queue_.erase(it);
    if (gave_up) {
      ++gave_up_;
      return Outcome::gave_up;
    }
    ++refused_expired_;
    return Outcome::wait_expired;
  }
  observeWait(*waited_s);
  return Outcome::admitted;
}

// The slot passes straight to the oldest waiter, so a newcomer can never overtake the queue.
void Admission::release() {
  std::lock_guard<std::mutex> lock(mu_);
  if (queue_.empty()) {
    --in_flight_;
    return;
  }
  Waiter* next = queue_.front();
  queue_.pop_front();
  next->admitted = true;
  next->cv.notify_one();
}

long Admission::inFlight() const {
  std::lock_guard<std::mutex> lock(mu_);
  return in_flight_;
}

long Admission::queued() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<long>(queue_.size());
}

void Admission::observeWait(double seconds) {
  for (size_t i = 0; i < kWaitBuckets.size(); ++i)
    if (seconds <= kWaitBuckets[i]) ++wait_counts_[i];
  ++waits_;
  wait_sum_ += seconds;
  if (seconds > wait_max_) wait_max_ = seconds;
}

std::string Admission::render() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::ostringstream out;
  out << "# HELP roadmap_queue_depth Queries waiting for a computing slot.\n"
      << "# TYPE roadmap_queue_depth gauge\nroadmap_queue_depth " << queue_.size() << "\n"
      << "# HELP roadmap_queue_limit Largest number of queries that may wait (--max-queue).\n"
      << "# TYPE roadmap_queue_limit gauge\nroadmap_queue_limit " << max_queue_ << "\n"
      << "# HELP roadmap_queries_computing Queries holding a computing slot (at most --max-in-flight).\n"
      << "# TYPE roadmap_queries_computing gauge\nroadmap_queries_computing " << in_flight_ << "\n"
      << "# HELP roadmap_queue_wait_seconds Time admitted queries waited in the queue.\n"
      << "# TYPE roadmap_queue_wait_seconds histogram\n";
  for (size_t i = 0; i < kWaitBuckets.size(); ++i)
    out << "roadmap_queue_wait_seconds_bucket{le=\"" << kWaitBuckets[i] << "\"} " << wait_counts_[i] << "\n";
  out << "roadmap_queue_wait_seconds_bucket{le=\"+Inf\"} " << waits_ << "\n"
      << "roadmap_queue_wait_seconds_sum " << wait_sum_ << "\nroadmap_queue_wait_seconds_count " << waits_ << "\n"
      << "# HELP roadmap_queue_wait_max_seconds Longest wait of an admitted query since start.\n"
      << "# TYPE roadmap_queue_wait_max_seconds gauge\nroadmap_queue_wait_max_seconds " << wait_max_ << "\n"
      << "# HELP roadmap_queue_refused_total Queries answered 503: queue full, or wait expired.\n"
      << "# TYPE roadmap_queue_refused_total counter\n"
      << "roadmap_queue_refused_total{reason=\"queue_full\"} " << refused_full_ << "\n"
      << "roadmap_queue_refused_total{reason=\"wait_expired\"} " << refused_expired_ << "\n"
      << "# HELP roadmap_queue_abandoned_total Waiters that left the queue: client gone or batch out of time.\n"
      << "# TYPE roadmap_queue_abandoned_total counter\nroadmap_queue_abandoned_total " << gave_up_ << "\n";
  return out.str();
}

std::optional<std::string> BatchSlots::acquire(const Deadline& bound) {
  double waited = 0;
  switch (a_.acquire(&waited, bound)) {
    case Admission::Outcome::admitted:
      return std::nullopt;
    case Admission::Outcome::queue_full:
      return std::string("the wait queue is full; retry later");
    case Admission::Outcome::gave_up:
      return std::string("stopped waiting for a slot");
    case Admission::Outcome::wait_expired:
      break;
  }
  return "waited " + std::to_string(a_.queueTimeout().count()) + " ms in the queue without a free slot; retry later";
}

}  // namespace roadmap::server
