// A shard file of a tiny roadmap replaced by the input, opened with Roadmap::open twice: against the
// catalog's record with checksum verification (a damaged file), and with the record's size and id count
// taken from the file and no verification (what --no-verify meets). Then every cube is read as a query
// reads it. Only std::runtime_error (StoreDamaged among them) is expected.
// max_len: 8192
#include <cstring>

#include "format.h"
#include "fuzz_support.h"
#include "hash.h"
#include "roadmap/store/fingerprint.h"

namespace {

void openAndTouch(const std::string& store, const roadmap::RoadmapRecord& record, bool verify) {
  roadmap::OpenOptions opts;
  opts.verify_checksums = verify;
  opts.threads = 1;
  try {
    roadmap::fuzz::touchRoadmap(*roadmap::Roadmap::open(store, record, opts));
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    roadmap::fuzz::finding(std::string("not a runtime_error: ") + e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roadmap;
  std::string store;
  // 4 samples per actuator and 10 cm cubes: one shard of 4 kB.
  const RoadmapRecord& built = fuzz::tinyStore(4, 0.1, &store).record;
  if (built.shards.size() != 1) fuzz::finding("the tiny roadmap has more than one shard");
  // The damaged copy lives in a directory of its own, so the built roadmap stays intact.
  static const std::string dir = [&] {
    std::string d = built.directory + "-damaged";
    std::filesystem::create_directories(store + "/" + d);
    return d;
  }();
  RoadmapRecord record = built;
  record.directory = dir;
  fuzz::writeFile(store + "/" + dir + "/" + record.shards[0].file_name, data, size);
  openAndTouch(store, record, true);

  record.shards[0].bytes = size;
  record.shards[0].checksum = fingerprintHex(hashBytes(data, size));
  if (size >= sizeof(ShardHeader)) {
    ShardHeader h;
    std::memcpy(&h, data, sizeof h);
    record.shards[0].id_count = h.id_count;
  }
  openAndTouch(store, record, false);
  openAndTouch(store, record, true);
  return 0;
}
