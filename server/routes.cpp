#include "roadmap_server/routes.h"

namespace roadmap::server {

const char* methodName(Method m) { return m == Method::Get ? "GET" : "POST"; }

const std::vector<Route>& routes() {
  static const std::vector<Route> table = {
      {"/v1/health", Method::Get, Responder::Health},
      {"/v1/roadmap", Method::Get, Responder::Engine, &Engine::roadmapInfo, "roadmap"},
      {"/metrics", Method::Get, Responder::Metrics},
      {"/v1/fk", Method::Post, Responder::Engine, &Engine::fk, "fk"},
      {"/v1/plan", Method::Post, Responder::Engine, &Engine::plan, "plan"},
      {"/v1/ik", Method::Post, Responder::Engine, &Engine::ik, "ik"},
      {"/v1/reach", Method::Post, Responder::Engine, &Engine::reach, "reach"},
      {"/v1/plan/batch", Method::Post, Responder::Batch, nullptr, "batch"},
      {"/", Method::Get, Responder::Static},
  };
  return table;
}

const Route* findRoute(const std::string& path) {
  for (const Route& r : routes())
    if (path == r.path) return &r;
  return nullptr;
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
