// The HTTP adapter over the engine (docs/spec.md 7). Owns the listening socket,
// the hardening of cpp-httplib 0.11.4, access logs, metrics and roadmap reloads.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "roadmap/api/engine.h"
#include "roadmap/server/access.h"
#include "roadmap/server/admission.h"
#include "roadmap/server/connection_watch.h"
#include "roadmap/server/metrics.h"
#include "roadmap/server/robot_registry.h"
#include "roadmap/server/routes.h"
#include "roadmap/server/static_files.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace roadmap::server {

// Reads a request's whole body when called (at most once): handlers admit a query first, so that a
// waiting query holds no body. Throws RequestError when the client sends less than it declared.
using BodyReader = std::function<std::string()>;

struct ServerConfig {
  std::string data_dir;
  std::string host = "127.0.0.1";
  int port = 8080;                  // 0: any free port
  int planner_threads = 0;          // relaxation workers shared by all queries; 0: every core
  int http_threads = 0;             // connections served at once; 0: max_in_flight + max_queue + 16
  size_t max_body_bytes = 4 << 20;  // ~100,000 cloud points at 6 decimals
  int max_in_flight = 8;            // plan/ik/fk queries computed at once; beyond: they wait in the queue
  int max_queue = 128;              // queries waiting; beyond: 503 at once
  int queue_timeout_ms = 60000;     // longest wait in the queue; then 503
  int read_timeout_s = 5, write_timeout_s = 10, keep_alive_timeout_s = 5;
  size_t keep_alive_max_requests = 100;
  bool verify_checksums = true;
  std::string web_dir;                     // the viewer's static files; empty: none
  EngineLimits limits;                     // also limits.max_batch: queries per POST /v1/plan/batch
  SceneLimits scenes;                      // uploaded scenes, all robots together (docs/spec.md 12.2)
  size_t max_scene_body_bytes = 16 << 20;  // body of PUT /v1/scenes/{name}
  std::string auth_tokens;                 // the token file (docs/http.md "Access control"); empty: access control off
  bool auth_health = false;                // health and metrics need the read scope too
};

class QueryServer {
 public:
  explicit QueryServer(ServerConfig config);
  ~QueryServer();

  // Binds the socket; returns the bound port (throws std::runtime_error on failure).
  int bind();
  // Serves until stop(); returns after in-flight requests have finished.
  void serve();
  void stop();
  // Reads the store's robots (RobotRegistry::refresh: a robot in use whose newest complete roadmap
  // changed switches to it; requests already running keep the roadmap they started with) and maps the
  // default robot if it is not mapped; the others are mapped on first use. Throws std::runtime_error
  // when the catalog cannot be read or holds no complete roadmap; a default robot that cannot be mapped
  // is unready while the others serve. Returns what happened.
  std::string reload();
  // Reads the token file again (a file that cannot be used keeps the tokens in force) and divides the
  // scene budget among its writing clients. Returns what happened.
  std::string reloadAccess();
  std::string describeAccess() const { return access_.describe(); }

 private:
  ServerConfig config_;
  std::unique_ptr<httplib::Server> http_;
  ThreadPool pool_;
  std::shared_ptr<SceneStore> scenes_;  // outlives every engine: reloads keep the uploaded scenes
  RobotRegistry robots_;
  Admission admission_;
  std::atomic<uint64_t> request_counter_{0};
  Metrics metrics_;
  std::chrono::steady_clock::time_point started_;
  StaticFiles static_files_;
  int listen_socket_ = -1;  // set by the socket-options hook, before bind
  ConnectionWatch watch_;   // cancels the queries of clients that went away
  AccessControl access_;

  void installRoutes();
  void dispatch(const httplib::Request& req, httplib::Response& res, const BodyReader& body);
  // The one place that maps a route's robot to its engine: the prefix's robot, or the default robot
  // for an unprefixed route. Null after answering the request with the error.
  std::shared_ptr<const Engine> engineFor(const RouteMatch& match, httplib::Response& res);
  // The robot a request's metrics are labelled with: a robot of the store, or "" (not per robot, unknown).
  std::string metricsRobot(const RouteMatch& match) const;
  void configureTransport();
  void installErrorHandlers();
  // Each true when it has answered the request with a refusal.
  bool refuseFromHeaders(const httplib::Request& req, httplib::Response& res) const;
  // `raw_ok`: a scene upload, which may also send application/octet-stream with a Scene-Source header.
  bool refuseBody(const httplib::Request& req, httplib::Response& res, size_t max_body, bool raw_ok) const;
  // Sets the request's client (clientOf) when it may go on.
  bool refuseAccess(const httplib::Request& req, httplib::Response& res, const Route& route, Method method) const;
  // The client the request's token named; "" without access control.
  static std::string clientOf(const httplib::Request& req);
  void logRequest(const httplib::Request& req, const httplib::Response& res);
  void health(const RouteMatch& match, httplib::Response& res) const;
  void listRobots(httplib::Response& res) const;
  void metrics(httplib::Response& res) const;
  void answer(const RouteMatch& match, const httplib::Request& req, httplib::Response& res, const BodyReader& body);
  AdmissionSlot admit(httplib::Response& res, const Deadline& bound);
  ConnectionWatch::Handle watchClient(const httplib::Request& req);
  void batch(const RouteMatch& match, const httplib::Request& req, httplib::Response& res, const BodyReader& body);
  void scenes(const RouteMatch& match, const httplib::Request& req, httplib::Response& res, const BodyReader& body);
  void serveStatic(const httplib::Request& req, httplib::Response& res) const;
  // The route table's route of a path (robot prefix included); the viewer's route for a file it serves.
  RouteMatch routeOf(const std::string& path) const;
};

}  // namespace roadmap::server
