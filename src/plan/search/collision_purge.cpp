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

namespace {

size_t secondCacheSize(const SampleSet& samples) {
  return samples.sectionCount() < 3 ? 0 : static_cast<size_t>(samples.section(0).size()) * samples.section(1).size();
}

}  // namespace

CollisionPurge::CollisionPurge(const SampleSet& samples, const RobotDescription& robot, const ObstacleList& obstacles,
                               double arm_radius)
    : samples_(samples),
      robot_(robot),
      arm_radius_(arm_radius),
      first_(new std::atomic<uint8_t>[samples.section(0).size()]()),
      second_(new std::atomic<uint8_t>[secondCacheSize(samples)]()) {
  for (const auto& ob : obstacles) obstacles_.push_back(ob.get());
  for (int j = 0; j < samples.sectionCount(); ++j) {
    const SectionSamples& section = samples.section(j);
    const SectionGeometry& g = robot.sections[j];
    std::vector<Bound> bounds;
    bounds.reserve(section.size());
    for (int i = 0; i < section.size(); ++i) {
      const SectionSample& s = section[i];
      // Up to a half turn the arc lies within half its chord of the chord's midpoint (the ends are the
      // farthest points); beyond, within L / 2 (arc length) of its midpoint. The joint adds sigma.
      Bound b = s.arc.phi <= 3.0 ? Bound{0.5 * s.arc_end.p, 0.5 * s.arc_end.p.norm()}
                                 : Bound{sectionPoint(s.arc, g.L, 0.5), 0.5 * g.L};
      b.radius += g.sigma;
      bounds.push_back(b);
    }
    bounds_.push_back(std::move(bounds));
  }
}

bool CollisionPurge::firstCollides(int s1) const {
  uint8_t v = first_[s1].load(std::memory_order_relaxed);
  if (v == kUnknown) {
    v = sectionCollides(0, Frame{}, s1, obstacles_, /*world=*/true) ? kCollides : kClear;
    first_[s1].store(v, std::memory_order_relaxed);
  }
  return v == kCollides;
}

bool CollisionPurge::secondCollides(int s1, int s2) const {
  std::atomic<uint8_t>& slot = second_[static_cast<size_t>(s1) * samples_.section(1).size() + s2];
  uint8_t v = slot.load(std::memory_order_relaxed);
  if (v == kUnknown) {
    v = sectionCollides(1, samples_.section(0)[s1].transform, s2, obstacles_) ? kCollides : kClear;
    slot.store(v, std::memory_order_relaxed);
  }
  return v == kCollides;
}

bool CollisionPurge::sectionCollides(int section, const Frame& base, int s,
                                     const std::vector<const Obstacle*>& obstacles, bool world) const {
  const SectionSample& sample = samples_.section(section)[s];
  const Bound& bound = bounds_[section][s];
  const Eigen::Vector3d center = applyFrame(base, bound.center);
  const double reach = bound.radius + arm_radius_ + kReachSlack;
  bool have_end = false;
  Frame end;  // made only when needed, the same way SampleSet::pose makes it
  for (const Obstacle* ob : obstacles) {
    if (ob->fartherThan(center, reach)) continue;  // clear of the whole section by kReachSlack
    if (!have_end) {
      end = world ? sample.arc_end : composeFrames(base, sample.arc_end);
      have_end = true;
    }
    if (sectionInCollision(*ob, base, sample.arc, end, robot_.sections[section], arm_radius_)) return true;
  }
  return false;
}

std::vector<const Obstacle*> CollisionPurge::nearCube(const Eigen::Vector3d& center, double half_edge) const {
  // Every point of the tip section and its joint lies within L + sigma (arc length) of the tip, the tip
  // within sqrt(3) half_edge of the centre.
  const SectionGeometry& tip = robot_.sections.back();
  const double reach = tip.L + tip.sigma + arm_radius_ + std::sqrt(3.0) * half_edge + kReachSlack;
  std::vector<const Obstacle*> near;
  for (const Obstacle* ob : obstacles_)
    if (!ob->fartherThan(center, reach)) near.push_back(ob);
  return near;
}

void CollisionPurge::verdicts(const uint32_t* ids, size_t count, const std::vector<const Obstacle*>& near,
                              char* hit) const {
  const int last = samples_.sectionCount() - 1;
  if (last == 0) {
    for (size_t k = 0; k < count; ++k) hit[k] = firstCollides(static_cast<int>(ids[k]));
    return;
  }
  const uint32_t tip_samples = static_cast<uint32_t>(samples_.section(last).size());
  int64_t run = -1;  // the id without its tip ordinal, of the current run
  bool prefix = false;
  Frame base;  // the tip section's base frame, as SampleSet::pose composes it
  for (size_t k = 0; k < count; ++k) {
    const SectionOrdinals o = samples_.decode(ids[k]);
    if (ids[k] / tip_samples != run) {
      run = ids[k] / tip_samples;
      prefix = firstCollides(o.s[0]) || (last >= 2 && secondCollides(o.s[0], o.s[1]));
      if (!prefix && (last >= 3 || !near.empty())) {
        base = samples_.section(0)[o.s[0]].transform;
        for (int j = 1; j < last && !prefix; ++j) {
          if (j >= 2) prefix = sectionCollides(j, base, o.s[j], obstacles_);
          base = composeFrames(base, samples_.section(j)[o.s[j]].transform);
        }
      }
    }
    hit[k] = prefix || (!near.empty() && sectionCollides(last, base, o.s[last], near));
  }
}

}  // namespace roadmap
