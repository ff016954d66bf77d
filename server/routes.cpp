#include "roadmap_server/routes.h"

namespace roadmap::server {

const char* methodName(Method m) { return m == Method::Get ? "GET" : "POST"; }

const std::vector<Route>& routes() {
  static const std::vector<Route> table = {
      {"/v1/health", Method::Get, Responder::Health, nullptr, nullptr, true},
      {"/v1/roadmap", Method::Get, Responder::Engine, &Engine::roadmapInfo, "roadmap", true},
      {"/metrics", Method::Get, Responder::Metrics},
      {"/v1/robots", Method::Get, Responder::Robots},
      {"/v1/fk", Method::Post, Responder::Engine, &Engine::fk, "fk", true},
      {"/v1/plan", Method::Post, Responder::Engine, &Engine::plan, "plan", true},
      {"/v1/ik", Method::Post, Responder::Engine, &Engine::ik, "ik", true},
      {"/v1/reach", Method::Post, Responder::Engine, &Engine::reach, "reach", true},
      {"/v1/plan/batch", Method::Post, Responder::Batch, nullptr, "batch", true},
      {"/", Method::Get, Responder::Static},
  };
  return table;
}

const Route* findRoute(const std::string& path) {
  for (const Route& r : routes())
    if (path == r.path) return &r;
  return nullptr;
}

RouteMatch matchRoute(const std::string& path) {
  static const std::string kPrefix = "/v1/robots/";
  RouteMatch m;
  if (path.compare(0, kPrefix.size(), kPrefix) != 0) {
    m.route = findRoute(path);
    return m;
  }
  const size_t slash = path.find('/', kPrefix.size());
  if (slash == std::string::npos) return m;
  m.prefixed = true;
  m.robot = path.substr(kPrefix.size(), slash - kPrefix.size());
  const Route* route = findRoute("/v1" + path.substr(slash));
  if (route && route->per_robot) m.route = route;
  return m;
}

bool validRobotName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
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
