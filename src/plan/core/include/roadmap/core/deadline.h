// The one deadline of a query, after OMPL's PlannerTerminationCondition: every stage that may run
// long (cube search, purge, relaxation, IK, refinement, the trajectory step) takes one and checks
// expired() at its own granularity. A value type; copying it shares the instant and the cancellation
// flag. Thread-safe.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>

namespace roadmap {

// Set once, by whoever stops a query early (its client went away); read by every copy of a Deadline.
using CancelFlag = std::shared_ptr<std::atomic<bool>>;

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;

  // Never expires.
  Deadline() = default;
  explicit Deadline(Clock::time_point at) : at_(at) {}
  // `ms` from now; ms <= 0 (or not finite) never expires.
  static Deadline afterMs(double ms, Clock::time_point from = Clock::now()) {
    if (!(ms > 0) || ms > 1e12) return Deadline();
    return Deadline(from + std::chrono::microseconds(static_cast<int64_t>(ms * 1000.0)));
  }

  // The same instant, and expired as soon as `flag` is set (cancellation).
  Deadline cancelledBy(CancelFlag flag) const {
    Deadline d = *this;
    d.cancel_ = std::move(flag);
    return d;
  }
  bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }

  bool expired() const { return cancelled() || (at_ != Clock::time_point::max() && Clock::now() > at_); }
  bool finite() const { return at_ != Clock::time_point::max(); }
  Clock::time_point at() const { return at_; }
  // Milliseconds left (0 when expired or cancelled; very large when it never expires).
  double remainingMs() const {
    if (cancelled()) return 0.0;
    if (!finite()) return 1e300;
    const double left = std::chrono::duration<double, std::milli>(at_ - Clock::now()).count();
    return left > 0 ? left : 0.0;
  }
  // The earlier of the two instants; cancelled by either's flag (one of them, if both have one:
  // callers give at most one flag per query).
  Deadline min(Deadline other) const {
    Deadline d = other.at_ < at_ ? other : *this;
    d.cancel_ = cancel_ ? cancel_ : other.cancel_;
    return d;
  }

 private:
  Clock::time_point at_ = Clock::time_point::max();
  CancelFlag cancel_;
};

}  // namespace roadmap
