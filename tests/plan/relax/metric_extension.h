// A metric that exists only in the tests, to show that a new metric needs only its traits and
// its kernel instantiations: per section (3 phi, theta), theta periodic. Its periodic
// coordinates are the odd ones (the product's angles metric wraps the even ones), so its
// kernels are not those of either product metric.
#pragma once

#include <cmath>

#include "roadmap/core/metric.h"

namespace roadmap::test_metrics {

struct WeightedBendMetric {
  static constexpr const char* kName = "weighted-bend";
  static constexpr bool periodic(int k) { return k % 2 == 1; }
  static constexpr double kDifferenceBound = HUGE_VAL;  // 3 phi has no bound of its own
  static void sectionFeature(double, double, const ArcParams& arc, double out[2]) {
    out[0] = 3.0 * arc.phi;
    out[1] = arc.theta;
  }
};

}  // namespace roadmap::test_metrics
