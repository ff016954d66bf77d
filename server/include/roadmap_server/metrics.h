// Request counters and latency histograms, rendered in the Prometheus text format.
// Thread-safe.
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace roadmap::server {

class Metrics {
 public:
  void observe(const std::string& route, int status, double seconds);
  std::string render(const std::string& roadmap_id, long inflight) const;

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
};

}  // namespace roadmap::server
