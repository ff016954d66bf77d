#include "roadmap/core/metric.h"

namespace roadmap {

const char* metricName(Metric metric) {
  return withMetric(metric, [](auto m) { return decltype(m)::kName; });
}

bool metricFromName(const std::string& name, Metric* metric) {
  for (Metric m : kMetrics)
    if (name == metricName(m)) {
      *metric = m;
      return true;
    }
  return false;
}

void sectionFeature(const SectionSample& s, Metric metric, double out[2]) {
  withMetric(metric, [&](auto m) { decltype(m)::sectionFeature(s.l1, s.l2, s.arc, out); });
}

Feature featureOfLengths(const ArmLengths& lengths, const RobotDescription& robot, Metric metric) {
  Feature f;
  for (int i = 0; i < robot.sectionCount(); ++i) {
    const double l1 = lengths[i][0], l2 = lengths[i][1], r = robot.sections[i].r;
    withMetric(metric, [&](auto m) { decltype(m)::sectionFeature(l1, l2, arcFromLengths(l1, l2, r), &f.v[2 * i]); });
  }
  return f;
}

}  // namespace roadmap
