#include "batch_report.h"

#include <cstdio>
#include <fstream>
#include <iostream>

#include "roadmap/util/command_line.h"

namespace roadmap {

uint64_t parseBytes(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  const std::string unit = end ? std::string(end) : "";
  const double scale = unit.empty()  ? 1
                       : unit == "K" ? 1024.0
                       : unit == "M" ? 1024.0 * 1024
                       : unit == "G" ? 1024.0 * 1024 * 1024
                                     : -1;
  if (text.empty() || end == text.c_str() || scale < 0 || !(value > 0) || value * scale > 1e18)
    throw UsageError(flag + " must be a positive number of bytes, with an optional K, M or G");
  return static_cast<uint64_t>(value * scale);
}

int reportBatch(const BatchResult& r, const std::string& store_dir, bool as_json, const std::string& summary_file) {
  const nlohmann::json j = r.toJson(store_dir);
  if (!summary_file.empty()) {
    std::ofstream out(summary_file, std::ios::trunc);
    out << j.dump(2) << "\n";
    if (!out) std::fprintf(stderr, "roadmap-build: %s: cannot write the summary\n", summary_file.c_str());
  }
  if (as_json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("batch into %s: %d built, %d skipped, %d failed in %.2f s wall (%d jobs, budget %.0f MiB)\n",
                store_dir.c_str(), r.built, r.skipped, r.failed, r.wall_seconds, r.jobs, r.memory_budget / 1048576.0);
    for (const BatchItem& i : r.items) {
      const std::string name = i.name.empty() ? "-" : i.name;
      if (i.status == "built")
        std::printf("  %-20s built    %s  %.2f s, peak RSS %.0f MiB (estimated %.0f MiB)\n", name.c_str(),
                    i.roadmap_id.c_str(), i.seconds, i.peak_rss_bytes / 1048576.0, i.estimated_peak_bytes / 1048576.0);
      else if (i.status == "skipped")
        std::printf("  %-20s skipped  %s  has fingerprint %s\n", name.c_str(), i.roadmap_id.c_str(),
                    i.fingerprint.c_str());
      else
        std::printf("  %-20s failed   %s\n", name.c_str(), i.error.c_str());
    }
  }
  return r.failed > 0 ? 1 : 0;
}

}  // namespace roadmap
