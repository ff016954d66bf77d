// parseRequestBody on arbitrary bytes: a JSON object or a RequestError, nothing else; an accepted body
// reads the same after a round trip through its own serialization.
// max_len: 4096
#include "fuzz_support.h"
#include "roadmap/api/request.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roadmap;
  const std::string body(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  try {
    j = parseRequestBody(body, 32);
  } catch (const RequestError&) {
    return 0;
  }
  if (!j.is_object()) fuzz::finding("an accepted body is not an object");
  try {
    if (parseRequestBody(j.dump(), 32) != j) fuzz::finding("an accepted body reads differently once dumped");
  } catch (const RequestError& e) {
    fuzz::finding(std::string("an accepted body is refused once dumped: ") + e.what());
  }
  return 0;
}
