// Byte-level checks for text that came from outside (request bodies, paths, headers). Pure functions.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace roadmap {

// True if `s` is well-formed UTF-8 (no overlongs, no surrogates, nothing above U+10FFFF).
// Otherwise false, and *bad_offset (if given) is the offset of the first byte that is not.
bool validUtf8(std::string_view s, size_t* bad_offset = nullptr);

// `s` safe to echo in a message: printable ASCII kept, every other byte as \xNN, cut to `max_len` bytes.
std::string printable(std::string_view s, size_t max_len = 200);

}  // namespace roadmap
