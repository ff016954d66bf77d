// A robot description file as roadmap-build --robot and the fleet job read it: namedRobotFromJson over
// the default robot, then what a build derives from it (the samples, the fingerprint). Only
// std::invalid_argument naming the field is expected; an accepted description survives its canonical
// form unchanged.
// max_len: 2048
#include "fuzz_support.h"
#include "roadmap/model/discretization.h"
#include "roadmap/model/robot_json.h"
#include "roadmap/store/fingerprint.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roadmap;
  nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  NamedRobot robot;
  try {
    robot = namedRobotFromJson(j, NamedRobot{});
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const nlohmann::json canonical = namedRobotToJson(robot);
  try {
    if (namedRobotToJson(namedRobotFromJson(canonical, NamedRobot{})) != canonical)
      fuzz::finding("an accepted robot description reads differently in its canonical form");
  } catch (const std::invalid_argument& e) {
    fuzz::finding(std::string("the canonical form of an accepted description is refused: ") + e.what());
  }
  (void)fingerprint(robot.robot, robot.disc);
  // A build's first step; bounded so that one input stays fast (1024 samples per actuator: a million a section).
  bool small = true;
  for (const SectionSampling& s : robot.disc.sections) small = small && s.samples_per_actuator <= 128;
  if (small) {
    try {
      (void)SampleSet(robot.robot, robot.disc).configurationCount();
    } catch (const std::invalid_argument&) {}
  }
  return 0;
}
