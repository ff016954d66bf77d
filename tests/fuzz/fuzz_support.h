// What the fuzz targets share: tiny roadmaps built once per process, a finding's report.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "arm_setup.h"
#include "roadmap/store/builder.h"
#include "roadmap/store/reader.h"

namespace roadmap::fuzz {

// Ends the run as a finding: libFuzzer saves the input that got here.
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

// A fresh directory under $TMPDIR (else /tmp), removed at a normal exit.
inline std::string tempDir(const std::string& name) {
  const char* base = std::getenv("TMPDIR");
  std::string dir =
      std::string(base && *base ? base : "/tmp") + "/roadmap-fuzz-" + name + "-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  static std::vector<std::string> made;
  if (made.empty())
    std::atexit([] {
      std::error_code ignored;
      for (const std::string& d : made) std::filesystem::remove_all(d, ignored);
    });
  made.push_back(dir);
  return dir;
}

// A store holding one roadmap of the default robot with `samples` per actuator and cubes of `cube_size`
// metres, built at the first call for these values.
inline const BuildResult& tinyStore(int samples, double cube_size, std::string* store_dir) {
  static std::map<std::pair<int, double>, std::pair<std::string, BuildResult>> built;
  auto& slot = built[{samples, cube_size}];
  if (slot.first.empty()) {
    BuildOptions opt;
    opt.store_dir = tempDir("store-" + std::to_string(samples) + "-" + std::to_string(built.size()));
    setSamples(opt.disc, samples);
    opt.disc.cube_size = cube_size;
    opt.threads = 1;
    opt.notice = [](const std::string&) {};
    slot.second = buildRoadmap(opt);
    slot.first = opt.store_dir;
  }
  *store_dir = slot.first;
  return slot.second;
}

inline void writeFile(const std::string& path, const uint8_t* data, size_t size) {
  std::filesystem::remove(path);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) finding("cannot write " + path);
}

// Reads what a mapped roadmap exposes, a bounded number of cubes and ids, as a query would: the span,
// the id check, then the ids' tips. Throws StoreDamaged where the store says it is damaged.
inline void touchRoadmap(const Roadmap& rm) {
  const CubeGrid& g = rm.grid();
  const uint64_t cubes = std::min<uint64_t>(g.cellCount(), 4096);
  for (uint64_t c = 0; c < cubes; ++c) {
    CubeKey key = g.key(c);
    IdSpan ids = rm.configsIn(key);
    rm.checkIds(ids, key);
    size_t n = 0;
    for (uint32_t id : ids) {
      if (++n > 8) break;
      (void)rm.tip(id);
    }
  }
}

}  // namespace roadmap::fuzz
