// The exact layered answer over clear motions (docs/spec.md 4.5-4.7 with 10.1): the minimum-cost sequence of one
// configuration per layer whose every consecutive motion passes the certified motion check. Lazy: relax,
// check the answer's own motions, exclude the pairs that collide, re-relax from the first layer that changed,
// until the answer's motions are all clear; a refused target gets its cheapest clear source at once, and as
// the rounds double the current path is certified from its end backwards, so that the certified motions
// soon hold a complete path (the incumbent answered at the deadline). Exact: the result equals an all-pairs relaxation
// over the pairs whose motion is clear (ties to the lowest source index). Per query; not shared between threads.
#pragma once

#include <cstdint>
#include <vector>

#include "roadmap/motion/validity.h"
#include "roadmap/relax/layered_relaxation.h"
#include "roadmap/store/reader.h"

namespace roadmap {

struct ClearLayeredPath {
  // GaveUp: more motions were rejected than ClearLayeredSearchInput::max_rejections allowed.
  // Incumbent: the deadline passed before the optimum was proven; the answer is the cheapest complete path
  // over the motions certified by then (docs/spec.md 12.1), not proven optimal. Timeout: none was certified.
  enum class Outcome { Found, NoPath, Timeout, GaveUp, Incumbent } outcome = Outcome::NoPath;
  double cost = 0;
  double unconstrained_cost = INFINITY;  // the optimum before any motion was excluded: a lower bound of cost
  std::vector<uint32_t> waypoints;       // one id per layer
  uint64_t relaxations = 0;              // edge weights evaluated, every round
  uint64_t rounds = 0;                   // relaxations of the layers (1 + re-relaxations)
  uint64_t edges_checked = 0;            // distinct motions given to the motion check
  uint64_t edges_rejected = 0;           // of which found not clear (then excluded)
  double min_clearance = INFINITY;  // of the answer's motion; +inf without obstacles (Incumbent: a coarser lower bound)
};

// What the search works on. layers[0]: the start configurations (cost 0); layers[i]: the free
// configurations of cube i, as roadmap ids. points[i]: their features in control.metric (and grid
// steps with max_step). The roadmap gives the ids' lengths; validity certifies motions.
struct ClearLayeredSearchInput {
  const std::vector<const std::vector<uint32_t>*>* layers = nullptr;
  std::vector<LayerPoints> points;
  const Roadmap* roadmap = nullptr;
  const ValidityChecker* validity = nullptr;
  RelaxationControl control;
  LayerRelaxationFn relax = relaxLayerTiled;
  uint64_t max_rejections = UINT64_MAX;  // give up after rejecting more motions than this
  // Past this many motions checked or weights evaluated, the incumbent (Outcome::Incumbent) once one exists.
  uint64_t incumbent_after_checks = UINT64_MAX, incumbent_after_relaxations = UINT64_MAX;
  bool answer_clearance = true;             // false: the answer's min_clearance is NaN (not computed)
  std::vector<float>* motion_us = nullptr;  // when set: each motion check's wall time (microseconds) appended
};

ClearLayeredPath searchClearLayeredPath(ClearLayeredSearchInput input);

}  // namespace roadmap
