#include "roadmap/sensors/pcd.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include "roadmap/sensors/lzf.h"
#include "roadmap/sensors/sensor_error.h"

namespace roadmap::sensors {

namespace {

using K = SensorError::Kind;

constexpr size_t kMaxHeaderBytes = 64 * 1024;
constexpr size_t kMaxFields = 256;
constexpr size_t kMaxPointBytes = 64 * 1024;
constexpr size_t kMaxDecodedBytes = size_t{256} << 20;  // a binary_compressed block, decompressed

[[noreturn]] void bad(const std::string& field, const std::string& message) {
  throw SensorError(K::Invalid, field, message);
}

struct Field {
  std::string_view name;
  size_t size = 0, count = 1;
  char type = 0;
  size_t offset = 0;  // in a point (ascii: in tokens)
};

struct Header {
  std::vector<Field> fields;
  size_t width = 0, height = 1, points = 0;
  bool has_width = false, has_points = false, has_size = false, has_type = false;
  std::string_view kind;  // the DATA kind
  size_t body_at = 0;     // the data's first byte
};

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

size_t count(std::string_view t, const std::string& keyword) {
  unsigned long long v = 0;
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size() || v > (1ull << 40))
    bad(keyword, keyword + " must hold non-negative integers (at most 2^40)");
  return static_cast<size_t>(v);
}

void listOf(const std::vector<std::string_view>& t, Header& h, const std::string& keyword) {
  if (h.fields.empty()) bad(keyword, keyword + " must come after FIELDS");
  if (t.size() - 1 != h.fields.size()) bad(keyword, keyword + " must have one entry per field of FIELDS");
}

Header readHeader(const uint8_t* data, size_t size) {
  Header h;
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  size_t at = 0;
  while (true) {
    if (at >= all.size() || at > kMaxHeaderBytes) bad("DATA", "the header ends without a DATA line");
    size_t nl = all.find('\n', at);
    const std::string_view line = all.substr(at, nl == std::string_view::npos ? std::string_view::npos : nl - at);
    at = nl == std::string_view::npos ? all.size() : nl + 1;
    const std::vector<std::string_view> t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string key(t[0]);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      if (t.size() < 2 || t.size() - 1 > kMaxFields) bad("FIELDS", "FIELDS must name 1 to 256 fields");
      h.fields.clear();
      for (size_t k = 1; k < t.size(); ++k) h.fields.push_back(Field{t[k]});
    } else if (key == "SIZE") {
      listOf(t, h, key);
      for (size_t k = 1; k < t.size(); ++k) {
        const size_t s = count(t[k], key);
        if (s != 1 && s != 2 && s != 4 && s != 8) bad("SIZE", "SIZE entries must be 1, 2, 4 or 8");
        h.fields[k - 1].size = s;
      }
      h.has_size = true;
    } else if (key == "TYPE") {
      listOf(t, h, key);
      for (size_t k = 1; k < t.size(); ++k) {
        if (t[k] != "F" && t[k] != "I" && t[k] != "U") bad("TYPE", "TYPE entries must be F, I or U");
        h.fields[k - 1].type = t[k][0];
      }
      h.has_type = true;
    } else if (key == "COUNT") {
      listOf(t, h, key);
      for (size_t k = 1; k < t.size(); ++k) {
        h.fields[k - 1].count = count(t[k], key);
        if (h.fields[k - 1].count == 0 || h.fields[k - 1].count > kMaxPointBytes)
          bad("COUNT", "COUNT entries must be in [1, 65536]");
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (t.size() != 2) bad(key, key + " must be one integer");
      const size_t v = count(t[1], key);
      if (key == "WIDTH") h.width = v, h.has_width = true;
      if (key == "HEIGHT") h.height = v;
      if (key == "POINTS") h.points = v, h.has_points = true;
    } else if (key == "DATA") {
      if (t.size() != 2) bad("DATA", "DATA must be ascii, binary or binary_compressed");
      h.kind = t[1];
      h.body_at = at;
      if (h.kind != "ascii" && h.kind != "binary" && h.kind != "binary_compressed")
        bad("DATA", "DATA must be ascii, binary or binary_compressed");
      break;
    } else {
      bad("header", "the header has a line that is not a PCD keyword");
    }
  }
  if (h.fields.empty()) bad("FIELDS", "the header has no FIELDS line");
  if (!h.has_size || !h.has_type) bad(h.has_size ? "TYPE" : "SIZE", "the header has no SIZE or no TYPE line");
  if (!h.has_width) bad("WIDTH", "the header has no WIDTH line");
  if (h.height != 0 && h.width > (size_t{1} << 40) / h.height) bad("WIDTH", "WIDTH * HEIGHT is too large");
  if (!h.has_points) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    bad("POINTS",
        "POINTS is " + std::to_string(h.points) + ", WIDTH * HEIGHT is " + std::to_string(h.width * h.height));
  size_t offset = 0, token = 0;
  for (Field& f : h.fields) {
    f.offset = h.kind == "ascii" ? token : offset;
    offset += f.size * f.count;
    token += f.count;
    if (offset > kMaxPointBytes) bad("SIZE", "a point is more than 65536 bytes");
  }
  return h;
}

const Field& axis(const Header& h, const char* name) {
  for (const Field& f : h.fields)
    if (f.name == name) {
      if (f.type != 'F' || (f.size != 4 && f.size != 8) || f.count != 1)
        bad(name, std::string("field ") + name + " must be of TYPE F, SIZE 4 or 8, COUNT 1");
      return f;
    }
  bad("FIELDS", "the cloud has no field x, y and z");
}

inline double readFloat(const uint8_t* p, size_t size) {
  uint64_t bits = 0;
  for (size_t k = 0; k < size; ++k) bits |= uint64_t{p[k]} << (8 * k);  // little-endian on any host
  if (size == 4) {
    const uint32_t b32 = static_cast<uint32_t>(bits);
    float f;
    std::memcpy(&f, &b32, 4);
    return f;
  }
  double d;
  std::memcpy(&d, &bits, 8);
  return d;
}

struct Sink {
  size_t max_points;
  std::vector<Eigen::Vector3d>& out;
  void add(double x, double y, double z) {
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) return;
    if (out.size() == max_points)
      throw SensorError(K::TooLarge, "points",
                        "the cloud holds more than " + std::to_string(max_points) + " finite points");
    out.emplace_back(x, y, z);
  }
};

double asciiValue(std::string_view t, const Field& f) {
  double v = 0;
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec == std::errc::result_out_of_range) return std::numeric_limits<double>::infinity();  // dropped
  if (ec != std::errc() || end != t.data() + t.size())
    bad("data", "a value of field " + std::string(f.name) + " is not a number");
  return f.size == 4 ? static_cast<double>(static_cast<float>(v)) : v;
}

void readAscii(std::string_view body, const Header& h, const Field* xyz[3], Sink& sink) {
  size_t tokens_per_point = 0;
  for (const Field& f : h.fields) tokens_per_point += f.count;
  size_t seen = 0, at = 0;
  while (at < body.size()) {
    size_t nl = body.find('\n', at);
    const std::string_view line = body.substr(at, nl == std::string_view::npos ? std::string_view::npos : nl - at);
    at = nl == std::string_view::npos ? body.size() : nl + 1;
    const std::vector<std::string_view> t = tokens(line);
    if (t.empty()) continue;
    if (seen == h.points) bad("POINTS", "the data holds more points than POINTS declares");
    if (t.size() != tokens_per_point)
      bad("data", "point " + std::to_string(seen) + " has " + std::to_string(t.size()) + " values, the fields make " +
                      std::to_string(tokens_per_point));
    sink.add(asciiValue(t[xyz[0]->offset], *xyz[0]), asciiValue(t[xyz[1]->offset], *xyz[1]),
             asciiValue(t[xyz[2]->offset], *xyz[2]));
    ++seen;
  }
  if (seen != h.points)
    bad("data",
        "the data ends after " + std::to_string(seen) + " of the " + std::to_string(h.points) + " points declared");
}

}  // namespace

std::vector<Eigen::Vector3d> parsePcd(const uint8_t* data, size_t size, size_t max_declared, size_t max_points) {
  const Header h = readHeader(data, size);
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const size_t body_at = h.body_at;
  const std::string_view kind = h.kind;
  if (h.points > max_declared)
    throw SensorError(K::TooLarge, "POINTS",
                      "the cloud declares " + std::to_string(h.points) + " points, at most " +
                          std::to_string(max_declared) + " are accepted");
  const Field* xyz[3] = {&axis(h, "x"), &axis(h, "y"), &axis(h, "z")};
  std::vector<Eigen::Vector3d> out;
  Sink sink{max_points, out};
  const uint8_t* body = data + body_at;
  const size_t body_size = size - body_at;
  if (kind == "ascii") {
    readAscii(all.substr(body_at), h, xyz, sink);
    return out;
  }
  size_t point_bytes = 0;
  for (const Field& f : h.fields) point_bytes += f.size * f.count;
  const size_t bytes = point_bytes * h.points;
  out.reserve(std::min(h.points, max_points));
  if (kind == "binary") {
    if (body_size < bytes)
      bad("data", "the binary data holds " + std::to_string(body_size) + " bytes, POINTS * point size is " +
                      std::to_string(bytes));
    for (size_t i = 0; i < h.points; ++i) {
      const uint8_t* p = body + i * point_bytes;
      sink.add(readFloat(p + xyz[0]->offset, xyz[0]->size), readFloat(p + xyz[1]->offset, xyz[1]->size),
               readFloat(p + xyz[2]->offset, xyz[2]->size));
    }
    return out;
  }
  // binary_compressed: two little-endian uint32 (compressed, uncompressed size), then one LZF block of the
  // fields one after the other (all points' x, then all points' y, ...). Bytes after the data are ignored,
  // as PCL does (its older writers left the file's preallocated tail).
  if (body_size < 8) bad("data", "the compressed data ends before its sizes");
  const size_t compressed = body[0] | body[1] << 8 | body[2] << 16 | size_t{body[3]} << 24;
  const size_t uncompressed = body[4] | body[5] << 8 | body[6] << 16 | size_t{body[7]} << 24;
  if (compressed > body_size - 8)
    bad("data", "the compressed block declares " + std::to_string(compressed) + " bytes, " +
                    std::to_string(body_size - 8) + " follow");
  if (uncompressed != bytes)
    bad("data", "the compressed block declares " + std::to_string(uncompressed) +
                    " bytes decompressed, POINTS * point size is " + std::to_string(bytes));
  // An LZF block expands at most 88 times (3 bytes of back reference give 264): a larger claim is corrupt,
  // and refused before its buffer is allocated.
  if (bytes / 88 > compressed) bad("data", "the compressed block is too short for its declared size");
  if (bytes > kMaxDecodedBytes)
    throw SensorError(K::TooLarge, "data",
                      "the cloud decompresses to more than " + std::to_string(kMaxDecodedBytes) + " bytes");
  if (bytes == 0) return out;
  std::vector<uint8_t> plain(bytes);
  if (!lzfDecompress(body + 8, compressed, plain.data(), bytes))
    bad("data", "the compressed block is corrupt or does not decompress to its declared size");
  size_t start[3];
  for (int a = 0; a < 3; ++a) start[a] = xyz[a]->offset * h.points;  // offset in a point * points = offset of the field
  for (size_t i = 0; i < h.points; ++i)
    sink.add(readFloat(&plain[start[0] + i * xyz[0]->size], xyz[0]->size),
             readFloat(&plain[start[1] + i * xyz[1]->size], xyz[1]->size),
             readFloat(&plain[start[2] + i * xyz[2]->size], xyz[2]->size));
  return out;
}

}  // namespace roadmap::sensors
