#include "roadmap/server/metrics.h"

#include <sstream>

namespace roadmap::server {

const std::vector<double>& Metrics::buckets() {
  static const std::vector<double> b = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30};
  return b;
}

namespace {

template <class Histogram>
void add(Histogram& h, const std::vector<double>& buckets, double seconds) {
  if (h.counts.empty()) h.counts.assign(buckets.size(), 0);
  for (size_t i = 0; i < buckets.size(); ++i)
    if (seconds <= buckets[i]) {
      ++h.counts[i];
      break;
    }
  ++h.count;
  h.sum += seconds;
}

// `labels` without braces, e.g. route="/v1/plan"
template <class Histogram>
void renderHistogram(std::ostringstream& out, const std::string& name, const std::string& labels, const Histogram& h,
                     const std::vector<double>& buckets) {
  uint64_t cumulative = 0;
  for (size_t i = 0; i < buckets.size(); ++i) {
    cumulative += h.counts[i];
    out << name << "_bucket{" << labels << ",le=\"" << buckets[i] << "\"} " << cumulative << "\n";
  }
  out << name << "_bucket{" << labels << ",le=\"+Inf\"} " << h.count << "\n"
      << name << "_sum{" << labels << "} " << h.sum << "\n"
      << name << "_count{" << labels << "} " << h.count << "\n";
}

}  // namespace

void Metrics::observe(const std::string& route, const std::string& robot, int status, double seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  ++requests_[{route, status}];
  add(latency_[route], buckets(), seconds);
  if (robot.empty()) return;
  ++robot_requests_[{robot, route, status}];
  add(robot_latency_[{robot, route}], buckets(), seconds);
}

std::string Metrics::renderRobots(const std::vector<RobotStatus>& robots) {
  std::ostringstream out;
  out << "# HELP roadmap_robot_ready Whether a robot answers (mapped, or mappable on first use).\n"
      << "# TYPE roadmap_robot_ready gauge\n";
  for (const RobotStatus& r : robots) out << "roadmap_robot_ready{robot=\"" << r.name << "\"} " << r.ready << "\n";
  out << "# HELP roadmap_robot_mapped Whether a robot's roadmap is mapped.\n"
      << "# TYPE roadmap_robot_mapped gauge\n";
  for (const RobotStatus& r : robots) out << "roadmap_robot_mapped{robot=\"" << r.name << "\"} " << r.mapped << "\n";
  out << "# HELP roadmap_robot_info The roadmap each mapped robot serves.\n"
      << "# TYPE roadmap_robot_info gauge\n";
  for (const RobotStatus& r : robots)
    if (r.mapped) out << "roadmap_robot_info{robot=\"" << r.name << "\",roadmap=\"" << r.roadmap->id << "\"} 1\n";
  return out.str();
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
  for (const auto& [route, h] : latency_)
    renderHistogram(out, "roadmap_request_duration_seconds", "route=\"" + route + "\"", h, buckets());
  out << "# HELP roadmap_robot_requests_total HTTP requests of the per-robot routes by robot, route and status.\n"
      << "# TYPE roadmap_robot_requests_total counter\n";
  for (const auto& [key, n] : robot_requests_)
    out << "roadmap_robot_requests_total{robot=\"" << std::get<0>(key) << "\",route=\"" << std::get<1>(key)
        << "\",status=\"" << std::get<2>(key) << "\"} " << n << "\n";
  out << "# HELP roadmap_robot_request_duration_seconds Latency of the per-robot routes by robot and route.\n"
      << "# TYPE roadmap_robot_request_duration_seconds histogram\n";
  for (const auto& [key, h] : robot_latency_)
    renderHistogram(out, "roadmap_robot_request_duration_seconds",
                    "robot=\"" + key.first + "\",route=\"" + key.second + "\"", h, buckets());
  out << "# HELP roadmap_queries_in_flight Plan, IK and FK queries being answered.\n"
      << "# TYPE roadmap_queries_in_flight gauge\n"
      << "roadmap_queries_in_flight " << inflight << "\n"
      << "# HELP roadmap_info The roadmap being served.\n"
      << "# TYPE roadmap_info gauge\n"
      << "roadmap_info{roadmap=\"" << roadmap_id << "\"} 1\n";
  return out.str();
}

}  // namespace roadmap::server
