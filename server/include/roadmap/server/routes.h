// The one route table: it drives the server's header checks (which paths exist, which
// method each takes, which read a body), its handlers, and `roadmap-query --endpoint`.
// A new endpoint is a row here (and, if the engine answers it, a unit in src/api/endpoints/ and an
// Engine method).
#pragma once

#include <string>
#include <vector>

#include "roadmap/api/engine.h"

namespace roadmap::server {

enum class Method { Get, Post, Put, Delete };
const char* methodName(Method m);

// Who answers a route: the engine (transport-neutral), or the server itself. Static is the viewer: its
// row "/" also stands for every file the viewer's directory serves (static_files.h). Robots is the list of
// the store's robots (docs/spec.md 12.3).
// Scenes is /v1/scenes and /v1/scenes/{name} (docs/spec.md 12.2). OpenApi is the API's own description.
enum class Responder { Engine, Health, Metrics, Batch, Static, Robots, Scenes, OpenApi };

using EngineCall = nlohmann::json (Engine::*)(const nlohmann::json& request, const RequestBounds& bounds) const;

struct Route {
  const char* path;
  Method method;  // Post routes carry a JSON body, checked from the headers before it is read
  Responder responder;
  EngineCall call = nullptr;        // for Responder::Engine
  const char* tool_name = nullptr;  // `roadmap-query --endpoint` name, for engine routes and the batch
  bool per_robot = false;           // also served as /v1/robots/{name}/... for each robot (docs/spec.md 12.3)
  bool named_items = false;         // also PATH/{name}, which takes GET, PUT and DELETE
};

// A path matched to its route and, under /v1/robots/{name}/, the robot it names (docs/spec.md 12.3).
struct RouteMatch {
  const Route* route = nullptr;  // nullptr: no such endpoint
  bool prefixed = false;         // the path named a robot; unprefixed per-robot routes serve the default robot
  std::string robot;             // as written in the path: check isValidRobotName() before echoing it
  std::string item;              // PATH/{item} of a route with named items, as written: check before echoing
  bool has_item = false;
};

// The methods a matched route takes, HEAD aside (HEAD goes wherever GET does).
std::vector<Method> allowedMethods(const RouteMatch& match);
// Whether a request by this method carries a JSON body, checked from the headers before it is read.
inline bool takesBody(Method m) { return m == Method::Post || m == Method::Put; }

// The one place that maps a robot prefix to a route: "/v1/robots/NAME/REST" is the per-robot route
// "/v1/REST" for robot NAME; any other path is its route of the table.
RouteMatch matchRoute(const std::string& path);
// What a robot name is (isValidRobotName, roadmap/model/robot.h), for the messages that refuse a path's name
// without echoing it.
constexpr const char* kRobotNameRule = "robot names are 1 to 64 of a-z, 0-9, _ and -, starting with a letter or digit";

const std::vector<Route>& routes();
// The route of an exact path, or nullptr.
const Route* findRoute(const std::string& path);
// The route (engine or batch) roadmap-query calls `name`, or nullptr.
const Route* findToolRoute(const std::string& name);
// "roadmap, fk, plan, ik, batch": the names findToolRoute knows.
std::string toolNames();

}  // namespace roadmap::server
