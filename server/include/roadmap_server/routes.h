// The one route table: it drives the server's header checks (which paths exist, which
// method each takes, which read a body), its handlers, and `roadmap-query --endpoint`.
// A new endpoint is a row here (and, if the engine answers it, a unit in src/api/endpoints/ and an
// Engine method).
#pragma once

#include <string>
#include <vector>

#include "roadmap/engine.h"

namespace roadmap::server {

enum class Method { Get, Post };
const char* methodName(Method m);

// Who answers a route: the engine (transport-neutral), or the server itself. Static is the viewer: its
// row "/" also stands for every file the viewer's directory serves (static_files.h).
enum class Responder { Engine, Health, Metrics, Batch, Static };

using EngineCall = nlohmann::json (Engine::*)(const nlohmann::json& request) const;

struct Route {
  const char* path;
  Method method;  // Post routes carry a JSON body, checked from the headers before it is read
  Responder responder;
  EngineCall call = nullptr;        // for Responder::Engine
  const char* tool_name = nullptr;  // `roadmap-query --endpoint` name, for engine routes and the batch
};

const std::vector<Route>& routes();
// The route of an exact path, or nullptr.
const Route* findRoute(const std::string& path);
// The route (engine or batch) roadmap-query calls `name`, or nullptr.
const Route* findToolRoute(const std::string& name);
// "roadmap, fk, plan, ik, batch": the names findToolRoute knows.
std::string toolNames();

}  // namespace roadmap::server
