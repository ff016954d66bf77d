#include "sensor_json.h"

#include <limits>

#include "base64.h"
#include "request_fields.h"
#include "roadmap/sensors/depth_image.h"
#include "roadmap/sensors/pcd.h"
#include "roadmap/sensors/sensor_error.h"

namespace roadmap {

using nlohmann::json;
using sensors::SensorError;

namespace {

double number(const json& o, const std::string& p, const char* name, double fallback, bool required = false) {
  const json* v = field(o, name);
  if (!v || v->is_null()) {
    if (required) requireField(o, p, name);
    return fallback;
  }
  if (!v->is_number()) invalid(p + "." + name + " must be a number, got " + typeName(*v));
  return v->get<double>();  // the decoder checks the range and names the field
}

sensors::Pose poseField(const json& o, const std::string& p) {
  const json& pose = requireField(o, p, "pose");
  const std::string pp = p + ".pose";
  expectObject(pose, pp, {"position", "orientation"});
  sensors::Pose out;
  out.position = pointField(requireField(pose, pp, "position"), pp + ".position");
  const json& q = requireField(pose, pp, "orientation");
  if (!q.is_array() || q.size() != 4) invalid(pp + ".orientation must be a unit quaternion [w, x, y, z]");
  for (int k = 0; k < 4; ++k) {
    if (!q[k].is_number()) invalid(pp + ".orientation[" + std::to_string(k) + "] must be a number");
    out.orientation[k] = q[k].get<double>();
  }
  return out;
}

// The data: the raw body, or the JSON's base64 "data" (which the raw form must not have).
std::string dataOf(const json& o, const std::string& p, const std::string* raw) {
  const json* d = field(o, "data");
  if (raw) {
    if (d) invalid(ErrorCode::UnknownField, p + ".data must not be given with a raw body: the body is the data");
    return *raw;
  }
  if (!d) invalid(ErrorCode::MissingField, "missing field " + p + ".data (base64), or send the data as the raw body");
  if (!d->is_string()) invalid(p + ".data must be a base64 string");
  std::optional<std::string> bytes = decodeBase64(d->get_ref<const std::string&>());
  if (!bytes) invalid(p + ".data is not valid base64 (RFC 4648, no line breaks)");
  return std::move(*bytes);
}

size_t integerOr(const json& o, const std::string& p, const char* name, size_t fallback, int64_t max) {
  const json* v = field(o, name);
  if (!v || v->is_null()) return fallback;
  return static_cast<size_t>(integerNumber(*v, p + "." + name, 1, max));
}

std::vector<Eigen::Vector3d> depthPoints(const json& o, const std::string* raw, const SceneLimits& limits,
                                         std::string* data) {
  const std::string p = "depth_image";
  expectObject(o, p,
               {"width", "height", "fx", "fy", "cx", "cy", "encoding", "depth_scale", "min_depth", "max_depth",
                "stride", "pose", "data"});
  sensors::DepthImage im;
  im.width = static_cast<size_t>(integerNumber(requireField(o, p, "width"), p + ".width", 1, 1 << 20));
  im.height = static_cast<size_t>(integerNumber(requireField(o, p, "height"), p + ".height", 1, 1 << 20));
  im.fx = number(o, p, "fx", 0, true);
  im.fy = number(o, p, "fy", 0, true);
  im.cx = number(o, p, "cx", 0, true);
  im.cy = number(o, p, "cy", 0, true);
  const json& enc = requireField(o, p, "encoding");
  if (enc != "uint16" && enc != "float32") invalid(p + ".encoding must be \"uint16\" or \"float32\"");
  im.encoding = enc == "uint16" ? sensors::DepthEncoding::Uint16 : sensors::DepthEncoding::Float32;
  if (im.encoding == sensors::DepthEncoding::Float32 && field(o, "depth_scale"))
    invalid(p + ".depth_scale is for uint16 depths only (float32 depths are metres)");
  im.depth_scale = number(o, p, "depth_scale", 0.001);
  im.min_depth = number(o, p, "min_depth", 0);
  im.max_depth = number(o, p, "max_depth", std::numeric_limits<double>::infinity());
  im.stride = integerOr(o, p, "stride", 1, 1024);
  im.pose = poseField(o, p);
  *data = dataOf(o, p, raw);
  return sensors::projectDepthImage(im, reinterpret_cast<const uint8_t*>(data->data()), data->size(),
                                    limits.max_depth_pixels, limits.max_points);
}

std::vector<Eigen::Vector3d> pcdPoints(const json& o, const std::string* raw, const SceneLimits& limits,
                                       std::string* data) {
  const std::string p = "pcd";
  expectObject(o, p, {"pose", "data"});
  const sensors::Pose pose = poseField(o, p);
  *data = dataOf(o, p, raw);
  const Eigen::Isometry3d t = sensors::checkPose(pose);
  std::vector<Eigen::Vector3d> pts = sensors::parsePcd(reinterpret_cast<const uint8_t*>(data->data()), data->size(),
                                                       limits.max_depth_pixels, limits.max_points);
  for (Eigen::Vector3d& q : pts) q = t * q;
  return pts;
}

}  // namespace

bool isSensorScene(const json& body) {
  return body.is_object() && (body.contains("depth_image") || body.contains("pcd"));
}

DecodedCloud sensorCloud(const json& body, const std::string* raw, const SceneLimits& limits,
                         std::string* digest_input) {
  expectObject(body, "", {"depth_image", "pcd", "radius", "voxel_size", "obstacles"});
  const bool depth = body.contains("depth_image");
  if (depth && body.contains("pcd")) invalid("a scene has one sensor source: depth_image or pcd, not both");
  const char* name = depth ? "depth_image" : "pcd";
  const json& source = body.at(name);
  if (!source.is_object()) invalid(std::string(name) + " must be an object, got " + typeName(source));
  DecodedCloud cloud;
  cloud.fields = &body;
  cloud.path = name;
  std::string data;
  try {
    cloud.points = depth ? depthPoints(source, raw, limits, &data) : pcdPoints(source, raw, limits, &data);
  } catch (const SensorError& e) {
    const std::string message = cloud.path + "." + e.field + ": " + e.what();
    if (e.kind == SensorError::Kind::TooLarge)
      throw RequestError(ErrorCode::SceneTooLarge, "the scene is too large: " + message);
    throw RequestError(ErrorCode::InvalidField, message);
  }
  // The metadata without the data, built key by key: a copy of the body would copy its base64 too.
  json meta = json::object();
  for (const auto& item : body.items())
    if (item.key() != name) meta[item.key()] = item.value();
  json& described = meta[name] = json::object();
  for (const auto& item : source.items())
    if (item.key() != "data") described[item.key()] = item.value();
  *digest_input = meta.dump() + '\n' + data;
  return cloud;
}

}  // namespace roadmap
