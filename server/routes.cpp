#include "roadmap/server/routes.h"

namespace roadmap::server {

const char* methodName(Method m) {
  switch (m) {
    case Method::Get:
      return "GET";
    case Method::Post:
      return "POST";
    case Method::Put:
      return "PUT";
    case Method::Delete:
      return "DELETE";
  }
  return "GET";
}

std::vector<Method> allowedMethods(const RouteMatch& match) {
  if (match.route->named_items && match.has_item) return {Method::Get, Method::Put, Method::Delete};
  return {match.route->method};
}

const std::vector<Route>& routes() {
  static const std::vector<Route> table = {
      {"/v1/health", Method::Get, Responder::Health, nullptr, nullptr, true},
      {"/v1/roadmap", Method::Get, Responder::Engine, &Engine::roadmapInfo, "roadmap", true},
      {"/metrics", Method::Get, Responder::Metrics},
      {"/v1/robots", Method::Get, Responder::Robots},
      {"/v1/openapi.json", Method::Get, Responder::OpenApi},
      {"/v1/fk", Method::Post, Responder::Engine, &Engine::fk, "fk", true},
      {"/v1/plan", Method::Post, Responder::Engine, &Engine::plan, "plan", true},
      {"/v1/ik", Method::Post, Responder::Engine, &Engine::ik, "ik", true},
      {"/v1/reach", Method::Post, Responder::Engine, &Engine::reach, "reach", true},
      {"/v1/plan/batch", Method::Post, Responder::Batch, nullptr, "batch", true},
      {"/v1/scenes", Method::Get, Responder::Scenes, nullptr, nullptr, true, true},
      {"/", Method::Get, Responder::Static},
  };
  return table;
}

const Route* findRoute(const std::string& path) {
  for (const Route& r : routes())
    if (path == r.path) return &r;
  return nullptr;
}

namespace {

// The route of an exact path, or PATH/{item} of a route with named items.
void matchPath(const std::string& path, RouteMatch& m) {
  if ((m.route = findRoute(path))) return;
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == path.size()) return;
  const Route* parent = findRoute(path.substr(0, slash));
  if (!parent || !parent->named_items) return;
  m.route = parent;
  m.item = path.substr(slash + 1);
  m.has_item = true;
}

}  // namespace

RouteMatch matchRoute(const std::string& path) {
  static const std::string kPrefix = "/v1/robots/";
  RouteMatch m;
  if (path.compare(0, kPrefix.size(), kPrefix) != 0) {
    matchPath(path, m);
    return m;
  }
  const size_t slash = path.find('/', kPrefix.size());
  if (slash == std::string::npos) return m;
  m.prefixed = true;
  m.robot = path.substr(kPrefix.size(), slash - kPrefix.size());
  matchPath("/v1" + path.substr(slash), m);
  if (m.route && !m.route->per_robot) m = RouteMatch{nullptr, true, m.robot, {}, false};
  return m;
}

const Route* findToolRoute(const std::string& name) {
  for (const Route& r : routes())
    if (r.tool_name && name == r.tool_name) return &r;
  return nullptr;
}

std::string toolNames() {
  std::string out;
  for (const Route& r : routes())
    if (r.tool_name) out += (out.empty() ? "" : ", ") + std::string(r.tool_name);
  return out;
}

}  // namespace roadmap::server
