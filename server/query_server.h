// The HTTP adapter over the engine (SPEC section 7). Owns the listening socket,
// the hardening of cpp-httplib 0.11.4, access logs, metrics and roadmap reloads.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "metrics.h"
#include "roadmap/engine.h"
#include "routes.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}

namespace roadmap::server {

struct ServerConfig {
  std::string data_dir;
  std::string host = "127.0.0.1";
  int port = 8080;                 // 0: any free port
  int planner_threads = 0;         // relaxation workers shared by all queries; 0: every core
  int http_threads = 16;           // connections served at once
  size_t max_body_bytes = 4 << 20;  // ~100,000 cloud points at 6 decimals
  int max_in_flight = 8;           // plan/ik/fk queries answered at once; beyond: 503
  int read_timeout_s = 5, write_timeout_s = 10, keep_alive_timeout_s = 5;
  size_t keep_alive_max_requests = 100;
  bool verify_checksums = true;
  EngineLimits limits;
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
  // Loads the newest complete roadmap of the store and switches to it if it is new;
  // requests already running keep the roadmap they started with. Returns what happened.
  std::string reload();

 private:
  ServerConfig config_;
  std::unique_ptr<httplib::Server> http_;
  ThreadPool pool_;
  std::shared_ptr<const Engine> engine_;  // read and written with std::atomic_load/store
  std::mutex reload_mu_;
  std::atomic<long> in_flight_{0};
  std::atomic<uint64_t> request_counter_{0};
  Metrics metrics_;
  std::chrono::steady_clock::time_point started_;

  std::shared_ptr<const Engine> engine() const { return std::atomic_load(&engine_); }
  void installRoutes();
  void configureTransport();
  void installErrorHandlers();
  // Each true when it has answered the request with a refusal.
  bool refuseFromHeaders(const httplib::Request& req, httplib::Response& res) const;
  bool refuseBody(const httplib::Request& req, httplib::Response& res) const;
  void logRequest(const httplib::Request& req, const httplib::Response& res);
  void health(httplib::Response& res) const;
  void metrics(httplib::Response& res) const;
  void answer(const Route& route, const httplib::Request& req, httplib::Response& res);
};

}  // namespace roadmap::server
