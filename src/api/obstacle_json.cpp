// Obstacles of a request, parsed through a table keyed by "type".
#include <string>
#include <vector>

#include "request_fields.h"
#include "roadmap/request.h"

namespace roadmap {

using nlohmann::json;

namespace {

// One obstacle kind of the API. `fields` are its keys besides "type"; `parse` reads an
// object already known to have only those keys (path: "obstacles[k]" for messages).
// A new kind is a row here and a class implementing Obstacle (roadmap/obstacles.h).
struct ObstacleKind {
  const char* type;
  std::vector<const char*> fields;
  std::shared_ptr<const Obstacle> (*parse)(const json& o, const std::string& path);
};

std::shared_ptr<const Obstacle> parseSphere(const json& o, const std::string& p) {
  Eigen::Vector3d c = pointField(requireField(o, p, "center"), p + ".center");
  double r = finiteNumber(requireField(o, p, "radius"), p + ".radius", 0.0, 100.0);
  if (!(r > 0)) invalid(p + ".radius must be > 0");
  return std::make_shared<Sphere>(c, r);
}

const ObstacleKind kObstacleKinds[] = {{"sphere", {"center", "radius"}, parseSphere}};

// "a", "a" or "b", "a", "b" or "c"
std::string typeList() {
  std::string out;
  const size_t n = std::size(kObstacleKinds);
  for (size_t i = 0; i < n; ++i)
    out += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string("\"") + kObstacleKinds[i].type + "\"";
  return out;
}

std::vector<std::string> fieldsOf(const ObstacleKind* kind) {
  std::vector<std::string> names = {"type"};
  for (const ObstacleKind& k : kObstacleKinds)
    if (!kind || &k == kind) names.insert(names.end(), k.fields.begin(), k.fields.end());
  return names;
}

std::shared_ptr<const Obstacle> parseObstacle(const json& o, const std::string& p) {
  expectObjectOf(o, p, fieldsOf(nullptr));  // keys no kind has are unknown whatever the type
  const json& type = requireField(o, p, "type");
  const ObstacleKind* kind = nullptr;
  for (const ObstacleKind& k : kObstacleKinds)
    if (type.is_string() && type.get<std::string>() == k.type) kind = &k;
  if (!kind) invalid(p + ".type must be " + typeList());
  expectObjectOf(o, p, fieldsOf(kind));
  return kind->parse(o, p);
}

}  // namespace

ObstacleList parseObstacles(const json* j, size_t max_obstacles) {
  ObstacleList out;
  if (!j || j->is_null()) return out;
  if (!j->is_array()) invalid("obstacles must be an array");
  if (j->size() > max_obstacles)
    invalid(ErrorCode::TooManyObstacles,
            "obstacles holds " + std::to_string(j->size()) + " entries, at most " + std::to_string(max_obstacles));
  for (size_t k = 0; k < j->size(); ++k) out.push_back(parseObstacle((*j)[k], "obstacles[" + std::to_string(k) + "]"));
  return out;
}

}  // namespace roadmap
