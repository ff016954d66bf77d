// The metrics of configuration space; edge weights as docs/spec.md 4.6 defines them. Each
// metric is a traits struct M, and the planner's code is templates over M:
//   kId, kName           its Metric value, its name in requests and answers (withMetric, metricName)
//   sectionFeature(l1, l2, arc, out)   the 2 coordinates of one section in the metric's 6-space
//   periodic(k)          whether coordinate k is an angle of period 2 pi, kept in (-pi, pi] and
//                        compared the short way (constexpr: the relaxation kernels fold it)
//   kDifferenceBound     a bound on |a.v[k] - b.v[k]| for every coordinate of every two features,
//                        HUGE_VAL when there is none; the relaxation's float screen sizes its slack
//                        with min(kDifferenceBound, 2 max|x|)
//   kRefineScale         the refinement's variables are feature / kRefineScale
//   kRefineNonNegative   the section coordinate (0 or 1) the refinement keeps >= 0, or -1
//   sectionBending(x, r, w, dw)   inverse of sectionFeature for the refinement: from one
//                        section's scaled coordinates x to its bending (u, v) (kinematics.h)
//                        and the Jacobian dw[i][j] = d w_i / d x_j
// The edge weight is the Euclidean distance of the features (periodic coordinates wrapped).
// A new metric is one traits struct here, its entry in Metric, kMetrics and withMetric(), and
// the explicit instantiations of its kernels in the relax room: tile::<isa>::kernels<M>() in
// each of tile_kernels_avx512.cpp, tile_kernels_avx2.cpp, tile_kernels_baseline.cpp, and
// kernels::leafWeights<M> in relaxation_kernels.cpp. Pure functions; thread-safe.
#pragma once

#include <cmath>
#include <iterator>
#include <string>

#include "roadmap/model/discretization.h"
#include "roadmap/model/kinematics.h"

namespace roadmap {

enum class Metric { Angles, Actuator };
constexpr Metric kMetrics[] = {Metric::Angles, Metric::Actuator};
constexpr int kMetricCount = static_cast<int>(std::size(kMetrics));

constexpr int kFeatureDims = 6;  // the three-section arm's
// Two coordinates a section; an arm of n sections uses the first 2n, the rest stay 0, so that
// every sum over kMaxFeatureDims equals the sum over 2n bit for bit.
constexpr int kMaxFeatureDims = 2 * kMaxSections;

// A configuration as a point of the metric's 2n-space, sections in order.
struct Feature {
  double v[kMaxFeatureDims] = {};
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
  static constexpr double kRefineScale = 1.0;
  static constexpr int kRefineNonNegative = 1;  // phi
  // (u, v) = phi (cos theta, sin theta).
  static void sectionBending(const double x[2], double, double w[2], double dw[2][2]) {
    const double theta = x[0], phi = x[1], c = std::cos(theta), s = std::sin(theta);
    w[0] = phi * c;
    w[1] = phi * s;
    dw[0][0] = -phi * s, dw[0][1] = c;
    dw[1][0] = phi * c, dw[1][1] = s;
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
  static constexpr double kRefineScale = 0.01;  // metres, brought near the angles' radians
  static constexpr int kRefineNonNegative = -1;
  static void sectionBending(const double x[2], double r, double w[2], double dw[2][2]) {
    const double s3 = std::sqrt(3.0);
    // y1 = sqrt2 l1 + l2 / sqrt2, y2 = sqrt(3/2) l2  =>  l2 = y2 / sqrt(3/2), l1 = (y1 - l2 / sqrt2) / sqrt2.
    const double k2 = kRefineScale / std::sqrt(1.5);
    const double dl1[2] = {kRefineScale / std::sqrt(2.0), -k2 / 2.0};
    const double l2 = k2 * x[1], l1 = dl1[0] * x[0] + dl1[1] * x[1];
    // u = (2 l1 - l2) / (sqrt3 r), v = l2 / r
    w[0] = (2 * l1 - l2) / (s3 * r);
    w[1] = l2 / r;
    dw[0][0] = 2 * dl1[0] / (s3 * r), dw[0][1] = (2 * dl1[1] - k2) / (s3 * r);
    dw[1][0] = 0.0, dw[1][1] = k2 / r;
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
  for (int k = 0; k < kMaxFeatureDims; ++k) {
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
// Precondition: lengths.size() == robot.sectionCount().
Feature featureOfLengths(const ArmLengths& lengths, const RobotDescription& robot, Metric metric);

}  // namespace roadmap
