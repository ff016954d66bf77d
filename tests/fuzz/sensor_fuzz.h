// What both sensor decoders must do with any input: answer finite points, at most `max_points` of them,
// or throw a SensorError naming its field; anything else is a finding.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "fuzz_support.h"
#include "roadmap/sensors/sensor_error.h"

namespace roadmap::fuzz {

template <class Decode>
void checkDecodedPoints(Decode&& decode, size_t max_points) {
  try {
    const std::vector<Eigen::Vector3d> pts = decode();
    if (pts.size() > max_points) finding("more points than the limit");
    for (const Eigen::Vector3d& p : pts)
      if (!p.allFinite()) finding("a point that is not finite");
  } catch (const roadmap::sensors::SensorError& e) {
    if (e.field.empty()) finding("a SensorError naming no field");
  } catch (const std::exception& e) {
    finding(std::string("not a SensorError: ") + e.what());
  }
}

}  // namespace roadmap::fuzz
