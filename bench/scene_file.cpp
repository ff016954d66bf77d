#include "scene_file.h"

#include <cstdint>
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

std::string base64Of(const std::string& bytes) {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

// A PCD file in the arm's base frame (its own frame, the identity pose), points of 5 mm: the scene body the
// server takes for it (docs/http.md "Scenes from sensors"). A depth image comes as a .json body of that form.
json readPcdFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("--scene: cannot read " + path);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return {{"pcd",
           {{"pose", {{"position", {0.0, 0.0, 0.0}}, {"orientation", {1.0, 0.0, 0.0, 0.0}}}},
            {"data", base64Of(bytes.str())}}},
          {"radius", 0.005}};
}

// Extension (lower case, with its dot) -> decoder to the scene body.
const std::pair<const char*, std::function<json(const std::string&)>> kDecoders[] = {
    {".json", readJsonBody},
    {".pcd", readPcdFile},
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
    const bool sensor = body.is_object() && (body.contains("pcd") || body.contains("depth_image"));
    if (!sensor && (!body.is_object() || !body.contains("obstacles") || !body["obstacles"].is_array()))
      throw std::invalid_argument("--scene: " + path + " has neither an \"obstacles\" array nor a sensor's data");
    return body;
  }
  std::string names;
  for (const auto& d : kDecoders) names += std::string(names.empty() ? "" : ", ") + d.first;
  throw std::invalid_argument("--scene: no reader for \"" + ext + "\" files (" + path + "); scene files: " + names);
}

}  // namespace roadmap::bench
