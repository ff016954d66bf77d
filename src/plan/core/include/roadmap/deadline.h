// The one deadline of a query, after OMPL's PlannerTerminationCondition: every stage that may run
// long (cube search, purge, relaxation, IK, refinement, the trajectory step) takes one and checks
// expired() at its own granularity. A value type; copying it shares the instant. Thread-safe.
#pragma once

#include <chrono>

namespace roadmap {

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

  bool expired() const { return at_ != Clock::time_point::max() && Clock::now() > at_; }
  bool finite() const { return at_ != Clock::time_point::max(); }
  Clock::time_point at() const { return at_; }
  // Milliseconds left (0 when expired; very large when it never expires).
  double remainingMs() const {
    if (!finite()) return 1e300;
    const double left = std::chrono::duration<double, std::milli>(at_ - Clock::now()).count();
    return left > 0 ? left : 0.0;
  }
  // The earlier of the two.
  Deadline min(Deadline other) const { return other.at_ < at_ ? other : *this; }

 private:
  Clock::time_point at_ = Clock::time_point::max();
};

}  // namespace roadmap
