// The metrics of configuration space (SPEC 4.5). Each is a traits struct:
//   kId                  its Metric value;  kName  its name in requests and answers
//   sectionFeature(l1, l2, arc, out)   the 2 coordinates of one section in the metric's 6-space
//   periodic(k)          whether coordinate k is an angle of period 2 pi (compared the short way)
// The edge weight is the Euclidean distance of the features (periodic coordinates wrapped).
// A new metric is a struct here, an entry of Metric and kMetrics, a case of withMetric(),
// and the lines instantiating its kernels (relaxation_kernels.cpp). Pure functions; thread-safe.
#pragma once

#include <cmath>
#include <iterator>
#include <string>

#include "roadmap/discretization.h"
#include "roadmap/kinematics.h"

namespace roadmap {

enum class Metric { Angles, Actuator };
constexpr Metric kMetrics[] = {Metric::Angles, Metric::Actuator};
constexpr int kMetricCount = static_cast<int>(std::size(kMetrics));

constexpr int kFeatureDims = 2 * kSections;

// A configuration as a point of the metric's 6-space, sections in order.
struct Feature {
  double v[kFeatureDims];
};

// (theta1, phi1, theta2, phi2, theta3, phi3); thetas periodic.
struct AnglesMetric {
  static constexpr Metric kId = Metric::Angles;
  static constexpr const char* kName = "angles";
  static constexpr bool periodic(int k) { return k % 2 == 0; }
  // thetas in (-pi, pi], phis in [0, 2 pi): no two coordinates differ by more than 2 pi.
  static constexpr double kDifferenceBound = 2 * M_PI;
  static void sectionFeature(double, double, const ArcParams& arc, double out[2]) {
    out[0] = arc.theta;
    out[1] = arc.phi;
  }
};

// Per section sqrt2 l1 + l2/sqrt2, sqrt(3/2) l2: their Euclidean distance equals that of the
// 9 length changes, since |dl1|^2 + |dl2|^2 + |dl1 + dl2|^2 = y^T y.
struct ActuatorMetric {
  static constexpr Metric kId = Metric::Actuator;
  static constexpr const char* kName = "actuator";
  static constexpr bool periodic(int) { return false; }
  static constexpr double kDifferenceBound = HUGE_VAL;  // none known
  static void sectionFeature(double l1, double l2, const ArcParams&, double out[2]) {
    out[0] = std::sqrt(2.0) * l1 + l2 / std::sqrt(2.0);
    out[1] = std::sqrt(1.5) * l2;
  }
};

// Calls f(AnglesMetric{}) or f(ActuatorMetric{}): the one switch from the value to the type.
template <class F>
decltype(auto) withMetric(Metric metric, F&& f) {
  if (metric == Metric::Actuator) return f(ActuatorMetric{});
  return f(AnglesMetric{});
}

const char* metricName(Metric metric);
// False when `name` is no metric's name.
bool metricFromName(const std::string& name, Metric* metric);

inline double wrapAngle(double d) {  // into (-pi, pi] for d in (-2pi, 2pi)
  if (d > M_PI) return d - 2.0 * M_PI;
  if (d <= -M_PI) return d + 2.0 * M_PI;
  return d;
}

template <class M>
inline double edgeWeight(const Feature& a, const Feature& b) {
  double sum = 0;
  for (int k = 0; k < kFeatureDims; ++k) {
    double d = a.v[k] - b.v[k];
    if (M::periodic(k)) d = wrapAngle(d);
    sum += d * d;
  }
  return std::sqrt(sum);
}
inline double edgeWeight(const Feature& a, const Feature& b, Metric metric) {
  return withMetric(metric, [&](auto m) { return edgeWeight<decltype(m)>(a, b); });
}

// Distance along coordinate k from x to the interval [lo, hi]; a periodic coordinate may
// reach it the other way round: outside [lo, hi] the two ways are g and 2 pi - (hi - lo) - g.
template <class M>
inline double gapToInterval(int k, double x, double lo, double hi) {
  double g = std::max(lo - x, 0.0) + std::max(x - hi, 0.0);
  if (M::periodic(k)) g = std::min(g, 2.0 * M_PI - (hi - lo) - g);
  return g;
}
// Distance along coordinate k between the intervals [lo, hi] and [glo, ghi].
template <class M>
inline double gapBetweenIntervals(int k, double lo, double hi, double glo, double ghi) {
  double d = std::max(std::max(lo - ghi, glo - hi), 0.0);
  if (M::periodic(k)) d = std::min(d, 2.0 * M_PI - (std::max(hi, ghi) - std::min(lo, glo)));
  return d;
}

// The metric's coordinates of one section sample, and of continuous lengths (as for samples).
void sectionFeature(const SectionSample& s, Metric metric, double out[2]);
Feature featureOfLengths(const ArmLengths& lengths, const RobotDescription& robot, Metric metric);

}  // namespace roadmap
