#include "roadmap_server/metrics.h"

#include <sstream>

namespace roadmap::server {

const std::vector<double>& Metrics::buckets() {
  static const std::vector<double> b = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30};
  return b;
}

void Metrics::observe(const std::string& route, int status, double seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  ++requests_[{route, status}];
  Histogram& h = latency_[route];
  if (h.counts.empty()) h.counts.assign(buckets().size(), 0);
  for (size_t i = 0; i < buckets().size(); ++i)
    if (seconds <= buckets()[i]) {
      ++h.counts[i];
      break;
    }
  ++h.count;
  h.sum += seconds;
}

std::string Metrics::render(const std::string& roadmap_id, long inflight) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::ostringstream out;
  out << "# HELP roadmap_requests_total HTTP requests by route and status.\n"
      << "# TYPE roadmap_requests_total counter\n";
  for (const auto& [key, n] : requests_)
    out << "roadmap_requests_total{route=\"" << key.first << "\",status=\"" << key.second << "\"} " << n << "\n";
  out << "# HELP roadmap_request_duration_seconds Request latency by route.\n"
      << "# TYPE roadmap_request_duration_seconds histogram\n";
  for (const auto& [route, h] : latency_) {
    uint64_t cumulative = 0;
    for (size_t i = 0; i < buckets().size(); ++i) {
      cumulative += h.counts[i];
      out << "roadmap_request_duration_seconds_bucket{route=\"" << route << "\",le=\"" << buckets()[i] << "\"} "
          << cumulative << "\n";
    }
    out << "roadmap_request_duration_seconds_bucket{route=\"" << route << "\",le=\"+Inf\"} " << h.count << "\n"
        << "roadmap_request_duration_seconds_sum{route=\"" << route << "\"} " << h.sum << "\n"
        << "roadmap_request_duration_seconds_count{route=\"" << route << "\"} " << h.count << "\n";
  }
  out << "# HELP roadmap_queries_in_flight Plan, IK and FK queries being answered.\n"
      << "# TYPE roadmap_queries_in_flight gauge\n"
      << "roadmap_queries_in_flight " << inflight << "\n"
      << "# HELP roadmap_info The roadmap being served.\n"
      << "# TYPE roadmap_info gauge\n"
      << "roadmap_info{roadmap=\"" << roadmap_id << "\"} 1\n";
  return out.str();
}

}  // namespace roadmap::server
