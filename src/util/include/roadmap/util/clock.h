// Wall-clock and host helpers for logs and catalog rows. Thread-safe.
#pragma once

#include <string>

namespace roadmap {

std::string utcNow();  // ISO 8601 with milliseconds, e.g. 2026-12-13T18:40:01.123Z
std::string hostName();

}  // namespace roadmap
