// Request counters and latency histograms, rendered in the Prometheus text format.
// Thread-safe.
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "roadmap/server/robot_registry.h"

namespace roadmap::server {

class Metrics {
 public:
  // `robot`: the robot of a per-robot route ("" for the others), also counted in the roadmap_robot_
  // series; the server-wide series count every request as before.
  void observe(const std::string& route, const std::string& robot, int status, double seconds);
  std::string render(const std::string& roadmap_id, long inflight) const;
  // Gauges of each robot: ready, mapped, the roadmap it serves.
  static std::string renderRobots(const std::vector<RobotStatus>& robots);

 private:
  static const std::vector<double>& buckets();
  struct Histogram {
    std::vector<uint64_t> counts;  // cumulative per bucket when rendered
    uint64_t count = 0;
    double sum = 0;
  };
  mutable std::mutex mu_;
  std::map<std::pair<std::string, int>, uint64_t> requests_;
  std::map<std::string, Histogram> latency_;
  std::map<std::tuple<std::string, std::string, int>, uint64_t> robot_requests_;  // robot, route, status
  std::map<std::pair<std::string, std::string>, Histogram> robot_latency_;        // robot, route
};

}  // namespace roadmap::server
