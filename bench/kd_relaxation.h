// The k-d tree relaxation the tiled kernels replaced, kept for relax-bench to compare
// against: branch and bound over a k-d tree of the sources with a minimum cost per node.
// Same results as relaxLayerAllPairs (ties to the lowest source index).
#pragma once

#include "roadmap/relax/layered_relaxation.h"

namespace roadmap {

// Returns false if the deadline passed (output then incomplete).
bool relaxLayer(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                const RelaxationControl& control, RelaxationOutput& out);

}  // namespace roadmap
