// A complete roadmap of a store, mapped read-only. Immutable; share it across
// threads through std::shared_ptr (a request keeps the roadmap it started with).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "roadmap/model/cube.h"
#include "roadmap/model/discretization.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/store/catalog.h"

namespace roadmap {

class MappedShard;

// Data of a mapped roadmap that contradict its catalog (an id beyond the configuration count, offsets
// beyond the file): the store was damaged, e.g. changed after it was loaded or loaded with --no-verify.
struct StoreDamaged : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct IdSpan {
  const uint32_t* first = nullptr;
  const uint32_t* last = nullptr;
  const uint32_t* begin() const { return first; }
  const uint32_t* end() const { return last; }
  size_t size() const { return static_cast<size_t>(last - first); }
  bool empty() const { return first == last; }
};

struct OpenOptions {
  bool verify_checksums = true;  // read every byte once and compare with the catalog
  int threads = 0;               // for verification; 0: every core
};

class Roadmap {
 public:
  // The newest complete roadmap of the store. Throws std::runtime_error naming
  // the store, the catalog or the offending file.
  static std::shared_ptr<const Roadmap> openNewest(const std::string& store_dir, const OpenOptions& opts = {});
  // The newest complete roadmap of this robot of the store (docs/spec.md 12.3).
  static std::shared_ptr<const Roadmap> openNewest(const std::string& store_dir, const std::string& robot,
                                                   const OpenOptions& opts = {});
  static std::shared_ptr<const Roadmap> open(const std::string& store_dir, const RoadmapRecord& record,
                                             const OpenOptions& opts = {});
  ~Roadmap();

  const RoadmapRecord& record() const { return record_; }
  const std::string& id() const { return record_.id; }
  const RobotDescription& robot() const { return record_.robot; }
  const SampleSet& samples() const { return samples_; }
  double cubeSize() const { return record_.disc.cube_size; }
  const CubeGrid& grid() const { return record_.grid; }
  uint64_t configurationCount() const { return record_.configurations; }

  // The ids of the configurations whose tip lies in `cube`, increasing; no copy. The span lies within
  // its file (throws StoreDamaged otherwise), but the ids are not checked: see checkIds().
  IdSpan configsIn(const CubeKey& cube) const;
  // Throws StoreDamaged if an id of `ids` is not below configurationCount(). Call before decoding them.
  void checkIds(const IdSpan& ids, const CubeKey& cube) const;

  SectionOrdinals ordinals(uint32_t id) const { return samples_.decode(id); }
  ArmLengths lengths(uint32_t id) const { return samples_.lengths(samples_.decode(id)); }
  Eigen::Vector3d tip(uint32_t id) const { return samples_.tip(samples_.decode(id)); }
  ArmPose pose(uint32_t id) const { return forwardKinematics(lengths(id), robot()); }

 private:
  Roadmap(const std::string& store_dir, const RoadmapRecord& record, const OpenOptions& opts);
  RoadmapRecord record_;
  SampleSet samples_;
  std::vector<std::unique_ptr<MappedShard>> shards_;
};

}  // namespace roadmap
