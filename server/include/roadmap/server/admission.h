// Admission of queries (docs/spec.md 11): at most `max_in_flight` computing, at most `max_queue` waiting in FIFO
// order, each waiting at most `queue_timeout`. A full queue is refused at once, on the caller's thread.
// Thread-safe.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <list>
#include <mutex>
#include <string>
#include <vector>

#include "roadmap/api/engine.h"

namespace roadmap::server {

class Admission {
 public:
  enum class Outcome { admitted, queue_full, wait_expired, gave_up };

  Admission(int max_in_flight, int max_queue, std::chrono::milliseconds queue_timeout);

  // Blocks until a computing slot is free (FIFO), the wait expires or the queue is full (at once), or
  // `bound` expires while it waits (gave_up: the client went away, or a batch ran out of time; the
  // waiter leaves the queue and frees its place). On `admitted` the caller owns a slot and must call
  // release(). `waited_s` is the time spent queued.
  Outcome acquire(double* waited_s, const Deadline& bound = Deadline());
  void release();

  int maxInFlight() const { return max_in_flight_; }
  int maxQueue() const { return max_queue_; }
  std::chrono::milliseconds queueTimeout() const { return queue_timeout_; }
  long inFlight() const;
  long queued() const;
  // Prometheus text: queue depth, in flight, wait-time histogram, refusals.
  std::string render() const;

 private:
  struct Waiter {
    std::condition_variable cv;
    bool admitted = false;
  };
  void observeWait(double seconds);  // mu_ held

  const int max_in_flight_, max_queue_;
  const std::chrono::milliseconds queue_timeout_;
  mutable std::mutex mu_;
  long in_flight_ = 0;
  std::list<Waiter*> queue_;  // front is admitted next
  std::vector<uint64_t> wait_counts_;
  uint64_t waits_ = 0, refused_full_ = 0, refused_expired_ = 0, gave_up_ = 0;
  double wait_sum_ = 0, wait_max_ = 0;
};

// Owns one slot from Admission::acquire until destroyed.
class AdmissionSlot {
 public:
  explicit AdmissionSlot(Admission* a = nullptr) : a_(a) {}
  AdmissionSlot(AdmissionSlot&& o) noexcept : a_(o.a_) { o.a_ = nullptr; }
  AdmissionSlot& operator=(AdmissionSlot&&) = delete;
  ~AdmissionSlot() {
    if (a_) a_->release();
  }

 private:
  Admission* a_;
};

// The queries of a batch, each admitted like a single query (Engine::planBatch takes these).
class BatchSlots final : public QuerySlots {
 public:
  explicit BatchSlots(Admission& admission) : a_(admission) {}
  std::optional<std::string> acquire(const Deadline& bound) override;
  void release() override { a_.release(); }

 private:
  Admission& a_;
};

}  // namespace roadmap::server
