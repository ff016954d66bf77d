#include "scene_file.h"

#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace roadmap::bench {

namespace {

using nlohmann::json;

json readJsonBody(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("--scene: cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  try {
    return json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw std::invalid_argument("--scene: " + path + " is not JSON (" + e.what() + ")");
  }
}

// Extension (lower case, with its dot) -> decoder to the scene body.
const std::pair<const char*, std::function<json(const std::string&)>> kDecoders[] = {
    {".json", readJsonBody},
};

std::string extensionOf(const std::string& path) {
  const size_t dot = path.rfind('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return "";
  std::string ext = path.substr(dot);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

}  // namespace

json loadSceneFile(const std::string& path) {
  const std::string ext = extensionOf(path);
  for (const auto& [known, decode] : kDecoders) {
    if (ext != known) continue;
    json body = decode(path);
    if (!body.is_object() || !body.contains("obstacles") || !body["obstacles"].is_array())
      throw std::invalid_argument("--scene: " + path + " has no \"obstacles\" array");
    return body;
  }
  std::string names;
  for (const auto& d : kDecoders) names += std::string(names.empty() ? "" : ", ") + d.first;
  throw std::invalid_argument("--scene: no reader for \"" + ext + "\" files (" + path + "); scene files: " + names);
}

}  // namespace roadmap::bench
