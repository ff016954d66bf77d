// LZF decompression (liblzf's format, as PCL's binary_compressed uses it), bounds-checked.
#pragma once

#include <cstddef>
#include <cstdint>

namespace roadmap::sensors {

// Decodes `in` into exactly `out_size` bytes at `out`. False when the block is corrupt (a back reference
// before the output's start, a literal or copy past either end) or does not decode to exactly out_size.
bool lzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size);

}  // namespace roadmap::sensors
