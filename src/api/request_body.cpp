// Request bodies are refused with a named reason whenever two readers could read them differently:
// invalid UTF-8, a NUL byte, a key given twice, nesting beyond the limit, or anything not JSON; and
// before they are parsed into a document when that document would take more memory than allowed.
#include <optional>
#include <set>
#include <vector>

#include "request_fields.h"
#include "roadmap/api/request.h"
#include "roadmap/util/text.h"

namespace roadmap {

using nlohmann::json;

namespace {

// One SAX pass that keeps nothing but what is needed to name the first problem found.
// What a parsed document holds per item, bytes (nlohmann::json on 64-bit: a 16-byte value, its slot in a
// vector grown up to twice its size; an object's map node with its key; a container's own header; a
// string's heap beyond its small-string buffer). An upper estimate: bodies of tiny items cost the most.
constexpr size_t kValueBytes = 32, kContainerBytes = 48, kKeyBytes = 80, kShortString = 15;

class StrictnessCheck : public nlohmann::json_sax<json> {
 public:
  StrictnessCheck(int max_depth, size_t max_bytes) : max_depth_(max_depth), max_bytes_(max_bytes) {}
  std::optional<ErrorCode> code;
  std::string message;

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t& s) override { return spend(s.size() > kShortString ? s.size() + 1 : 0) && value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(false); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    if (!spend(kKeyBytes + (k.size() > kShortString ? k.size() + 1 : 0))) return false;
    Frame& f = frames_.back();
    if (!f.keys.insert(k).second) {
      code = ErrorCode::DuplicateKey;
      message = "the key " + json(k).dump() + " appears twice in " + (frames_.size() == 1 ? "the request" : path()) +
                "; each key may appear once";
      return false;
    }
    f.key = k;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    code = ErrorCode::MalformedJson;
    message = "the request body is not valid JSON: " + printable(e.what());
    return false;
  }

 private:
  struct Frame {
    bool is_array = false;
    size_t index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  bool value() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().index;
    return spend(kValueBytes);
  }
  bool spend(size_t bytes) {
    bytes_ += bytes;
    if (bytes_ <= max_bytes_) return true;
    code = ErrorCode::PayloadTooLarge;
    message = "the request body would take more than " + std::to_string(max_bytes_ >> 20) +
              " MiB parsed (--max-parsed-mb); send fewer or larger items";
    return false;
  }
  bool open(bool is_array) {
    if (!spend(kContainerBytes)) return false;
    if (static_cast<int>(frames_.size()) >= max_depth_) {
      code = ErrorCode::NestingTooDeep;
      message = "JSON nesting is deeper than " + std::to_string(max_depth_) + " levels";
      return false;
    }
    frames_.push_back(Frame{is_array, 0, {}, {}});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return value();
  }
  // Where the current object sits, as "options" or "obstacles[2]".
  std::string path() const {
    std::string p;
    for (size_t i = 0; i + 1 < frames_.size(); ++i)
      p += frames_[i].is_array ? "[" + std::to_string(frames_[i].index) + "]"
                               : (p.empty() ? "" : ".") + printable(frames_[i].key);
    return p;
  }
  const int max_depth_;
  const size_t max_bytes_;
  size_t bytes_ = 0;
  std::vector<Frame> frames_;
};

}  // namespace

json parseRequestBody(const std::string& body, int max_depth, size_t max_parsed_bytes) {
  size_t bad = 0;
  if (!validUtf8(body, &bad))
    invalid(ErrorCode::InvalidUtf8, "the request body is not valid UTF-8 (byte " + std::to_string(bad) + ")");
  if (size_t nul = body.find('\0'); nul != std::string::npos)
    invalid(ErrorCode::NulInBody, "the request body contains a NUL byte (byte " + std::to_string(nul) + ")");
  StrictnessCheck check(max_depth, max_parsed_bytes);
  if (!json::sax_parse(body, &check) || check.code)
    invalid(check.code.value_or(ErrorCode::MalformedJson),
            check.message.empty() ? "the request body is not valid JSON" : check.message);
  json j = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) invalid(ErrorCode::MalformedJson, "the request body is not valid JSON");
  if (!j.is_object()) invalid("the request must be a JSON object");
  return j;
}

}  // namespace roadmap
