#include "collision_purge.h"

#include <cmath>

namespace roadmap {

namespace {

constexpr uint8_t kUnknown = 0, kClear = 1, kCollides = 2;
// Slack of the reach tests (a cube's section-3 reach, a section's bounding ball), far above rounding and
// the arc tests' conservative tolerance (kArcDistanceTolerance): an obstacle left out by them is clear of
// the section by at least this much, so sectionInCollision would have said "clear" too.
constexpr double kReachSlack = 1e-3;

}  // namespace

CollisionPurge::CollisionPurge(const SampleSet& samples, const RobotDescription& robot, const ObstacleList& obstacles,
                               double arm_radius)
    : samples_(samples),
      robot_(robot),
      arm_radius_(arm_radius),
      first_(new std::atomic<uint8_t>[samples.size()]()),
      second_(new std::atomic<uint8_t>[static_cast<size_t>(samples.size()) * samples.size()]()) {
  for (const auto& ob : obstacles) obstacles_.push_back(ob.get());
  bounds_.reserve(samples.size());
  for (int i = 0; i < samples.size(); ++i) {
    const SectionSample& s = samples[i];
    // Up to a half turn the arc lies within half its chord of the chord's midpoint (the ends are the
    // farthest points); beyond, within L / 2 (arc length) of its midpoint. The joint adds sigma.
    Bound b = s.arc.phi <= 3.0 ? Bound{0.5 * s.arc_end.p, 0.5 * s.arc_end.p.norm()}
                               : Bound{sectionPoint(s.arc, robot.L, 0.5), 0.5 * robot.L};
    b.radius += robot.sigma;
    bounds_.push_back(b);
  }
}

bool CollisionPurge::firstCollides(int s1) const {
  uint8_t v = first_[s1].load(std::memory_order_relaxed);
  if (v == kUnknown) {
    v = sectionCollides(Frame{}, s1, obstacles_, /*world=*/true) ? kCollides : kClear;
    first_[s1].store(v, std::memory_order_relaxed);
  }
  return v == kCollides;
}

bool CollisionPurge::secondCollides(int s1, int s2) const {
  std::atomic<uint8_t>& slot = second_[static_cast<size_t>(s1) * samples_.size() + s2];
  uint8_t v = slot.load(std::memory_order_relaxed);
  if (v == kUnknown) {
    v = sectionCollides(samples_[s1].transform, s2, obstacles_) ? kCollides : kClear;
    slot.store(v, std::memory_order_relaxed);
  }
  return v == kCollides;
}

bool CollisionPurge::sectionCollides(const Frame& base, int s, const std::vector<const Obstacle*>& obstacles,
                                     bool world) const {
  const SectionSample& sample = samples_[s];
  const Eigen::Vector3d center = applyFrame(base, bounds_[s].center);
  const double reach = bounds_[s].radius + arm_radius_ + kReachSlack;
  bool have_end = false;
  Frame end;  // made only when needed, the same way SampleSet::pose makes it
  for (const Obstacle* ob : obstacles) {
    if (ob->fartherThan(center, reach)) continue;  // clear of the whole section by kReachSlack
    if (!have_end) {
      end = world ? sample.arc_end : composeFrames(base, sample.arc_end);
      have_end = true;
    }
    if (sectionInCollision(*ob, base, sample.arc, end, robot_, arm_radius_)) return true;
  }
  return false;
}

std::vector<const Obstacle*> CollisionPurge::nearCube(const Eigen::Vector3d& center, double half_edge) const {
  // Every point of section 3 and its joint lies within L + sigma (arc length) of the tip, the tip within
  // sqrt(3) half_edge of the centre.
  const double reach = robot_.L + robot_.sigma + arm_radius_ + std::sqrt(3.0) * half_edge + kReachSlack;
  std::vector<const Obstacle*> near;
  for (const Obstacle* ob : obstacles_)
    if (!ob->fartherThan(center, reach)) near.push_back(ob);
  return near;
}

void CollisionPurge::verdicts(const uint32_t* ids, size_t count, const std::vector<const Obstacle*>& near,
                              char* hit) const {
  const int n = samples_.size();
  int run = -1;  // s1 * n + s2 of the current run
  bool prefix = false;
  Frame base3;  // section 3's base frame, as SampleSet::pose composes it
  for (size_t k = 0; k < count; ++k) {
    const SectionOrdinals o = samples_.decode(ids[k]);
    if (o.s[0] * n + o.s[1] != run) {
      run = o.s[0] * n + o.s[1];
      prefix = firstCollides(o.s[0]) || secondCollides(o.s[0], o.s[1]);
      if (!prefix && !near.empty()) base3 = composeFrames(samples_[o.s[0]].transform, samples_[o.s[1]].transform);
    }
    hit[k] = prefix || (!near.empty() && sectionCollides(base3, o.s[2], near));
  }
}

}  // namespace roadmap
