// roadmap-build --batch: its flags' byte sizes and its summary (human on stdout, JSON on stdout or a file).
#pragma once

#include <cstdint>
#include <string>

#include "roadmap/store/batch.h"

namespace roadmap {

// "123", "512K", "1500M", "8G" (powers of 1024); throws UsageError naming the flag.
uint64_t parseBytes(const std::string& flag, const std::string& text);

// Prints one line per robot (or the JSON with as_json), writes the JSON to summary_file if not empty;
// returns the exit status: 1 if any robot failed.
int reportBatch(const BatchResult& result, const std::string& store_dir, bool as_json, const std::string& summary_file);

}  // namespace roadmap
