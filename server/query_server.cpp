#include "query_server.h"

#include <httplib.h>

#include <cctype>
#include <chrono>
#include <cstdio>

#include "roadmap/catalog.h"

namespace roadmap::server {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

struct Route {
  const char* path;
  const char* method;
};
constexpr Route kRoutes[] = {{"/v1/health", "GET"}, {"/v1/roadmap", "GET"}, {"/metrics", "GET"},
                             {"/v1/fk", "POST"},    {"/v1/plan", "POST"},   {"/v1/ik", "POST"}};

const Route* findRoute(const std::string& path) {
  for (const Route& r : kRoutes)
    if (path == r.path) return &r;
  return nullptr;
}

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}
void replyError(httplib::Response& res, int status, const std::string& code, const std::string& message) {
  reply(res, status, errorBody(code, message));
  if (status == 503) res.set_header("Retry-After", "1");
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The request id: the client's X-Request-Id if it is short and plain, else a counter.
std::string requestId(const httplib::Request& req, uint64_t n) {
  std::string given = req.get_header_value("X-Request-Id");
  bool plain = !given.empty() && given.size() <= 64;
  for (char c : given) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_');
  return plain ? given : "r" + std::to_string(n);
}

// Per worker thread: when the request being served started, for the access log.
thread_local Clock::time_point t_started;
thread_local bool t_active = false;

}  // namespace

QueryServer::QueryServer(ServerConfig config)
    : config_(std::move(config)), http_(std::make_unique<httplib::Server>()), pool_(config_.planner_threads),
      started_(Clock::now()), static_files_(config_.web_dir) {
  installRoutes();
}

QueryServer::~QueryServer() = default;

std::string QueryServer::reload() {
  std::lock_guard<std::mutex> lock(reload_mu_);
  Catalog catalog(config_.data_dir, false);
  auto newest = catalog.newestComplete();
  if (!newest) throw std::runtime_error(catalog.path() + ": no complete roadmap in this store");
  auto current = engine();
  if (current && current->roadmap().id() == newest->id) return "already serving roadmap " + newest->id;
  OpenOptions open;
  open.verify_checksums = config_.verify_checksums;
  open.threads = config_.planner_threads;
  auto rm = Roadmap::open(config_.data_dir, *newest, open);
  std::atomic_store(&engine_, std::shared_ptr<const Engine>(std::make_shared<Engine>(rm, &pool_, config_.limits)));
  return (current ? "switched from roadmap " + current->roadmap().id() + " to " : "serving roadmap ") + newest->id;
}

int QueryServer::bind() {
  int port = config_.port;
  if (port == 0) {
    port = http_->bind_to_any_port(config_.host);
    if (port <= 0) throw std::runtime_error("cannot bind " + config_.host + " to a free port");
  } else if (!http_->bind_to_port(config_.host, port)) {
    throw std::runtime_error("cannot bind " + config_.host + ":" + std::to_string(port));
  }
  return port;
}

void QueryServer::serve() { http_->listen_after_bind(); }
void QueryServer::stop() { http_->stop(); }

// GET and HEAD of the viewer's files; other methods on them are 405.
bool QueryServer::serveStatic(const httplib::Request& req, httplib::Response& res) const {
  std::optional<StaticFile> file = static_files_.find(req.path);
  if (!file) return false;
  if (req.method != "GET" && req.method != "HEAD") {
    res.set_header("Allow", "GET");
    replyError(res, 405, "method_not_allowed", req.path + " accepts GET only");
    return true;
  }
  res.status = 200;
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_content(std::move(file->body), file->content_type);
  return true;
}

void QueryServer::installRoutes() {
  httplib::Server& s = *http_;
  const int http_threads = config_.http_threads;
  s.new_task_queue = [http_threads] { return new httplib::ThreadPool(static_cast<size_t>(http_threads)); };
  s.set_payload_max_length(config_.max_body_bytes);
  s.set_read_timeout(config_.read_timeout_s, 0);
  s.set_write_timeout(config_.write_timeout_s, 0);
  s.set_keep_alive_timeout(config_.keep_alive_timeout_s);
  s.set_keep_alive_max_count(config_.keep_alive_max_requests);
  s.set_tcp_nodelay(true);

  // Everything that can be refused from the headers alone is refused before the body is read.
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    t_started = Clock::now();
    t_active = true;
    res.set_header("X-Request-Id", requestId(req, ++request_counter_));
    const Route* route = findRoute(req.path);
    if (!route && serveStatic(req, res)) return httplib::Server::HandlerResponse::Handled;
    if (!route) {
      replyError(res, 404, "not_found", "no such endpoint: " + req.path);
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.method != route->method) {
      res.set_header("Allow", route->method);
      replyError(res, 405, "method_not_allowed", req.path + " accepts " + route->method + " only");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (std::string(route->method) != "POST") return httplib::Server::HandlerResponse::Unhandled;
    if (req.has_header("Transfer-Encoding")) {
      replyError(res, 411, "length_required", "chunked or other transfer encodings are not accepted; send Content-Length");
      return httplib::Server::HandlerResponse::Handled;
    }
    std::string encoding = lower(req.get_header_value("Content-Encoding"));
    if (!encoding.empty() && encoding != "identity") {
      replyError(res, 415, "unsupported_content_encoding", "request bodies must not be compressed (Content-Encoding: " + encoding + ")");
      return httplib::Server::HandlerResponse::Handled;
    }
    std::string type = lower(req.get_header_value("Content-Type"));
    std::string media = type.substr(0, type.find(';'));
    while (!media.empty() && media.back() == ' ') media.pop_back();
    if (media != "application/json") {
      replyError(res, 415, "unsupported_media_type",
                 "Content-Type must be application/json" + (type.empty() ? std::string() : ", got " + type));
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!req.has_header("Content-Length")) {
      replyError(res, 411, "length_required", "a Content-Length header is required");
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string length = req.get_header_value("Content-Length");
    char* end = nullptr;
    unsigned long long n = std::strtoull(length.c_str(), &end, 10);
    if (length.empty() || *end != '\0') {
      replyError(res, 400, "invalid_header", "Content-Length is not a number");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (n > config_.max_body_bytes) {
      replyError(res, 413, "payload_too_large",
                 "the body has " + length + " bytes, at most " + std::to_string(config_.max_body_bytes) + " are accepted");
      res.set_header("Connection", "close");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  // httplib answers some errors itself (bad request line, body over the limit) with an empty body.
  s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const char* code = res.status == 413 ? "payload_too_large" : res.status == 404 ? "not_found" : "bad_request";
    replyError(res, res.status, code, "the request was refused with HTTP status " + std::to_string(res.status));
  });

  s.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    std::fprintf(stderr, "roadmap-server: internal error on %s %s: %s\n", req.method.c_str(), req.path.c_str(),
                 what.c_str());
    replyError(res, 500, "internal", "internal error; see the server log");
  });

  s.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    double seconds = t_active ? std::chrono::duration<double>(Clock::now() - t_started).count() : 0.0;
    t_active = false;
    const Route* route = findRoute(req.path);
    const bool viewer = !route && res.status == 200;  // only served static files answer 200 off the table
    metrics_.observe(route ? route->path : viewer ? "static" : "other", res.status, seconds);
    std::string rid = res.get_header_value("X-Request-Id");
    std::fprintf(stderr, "%s %s %s %s %d %.3fms\n", utcNow().c_str(), rid.c_str(), req.method.c_str(),
                 req.path.c_str(), res.status, seconds * 1000.0);
  });

  s.Get("/v1/health", [this](const httplib::Request&, httplib::Response& res) {
    auto eng = engine();
    json body = {{"ready", eng != nullptr},
                 {"status", eng ? "ok" : "loading"},
                 {"roadmap", eng ? json(eng->roadmap().id()) : json(nullptr)},
                 {"in_flight", in_flight_.load()},
                 {"uptime_s", std::chrono::duration<double>(Clock::now() - started_).count()}};
    if (eng) body["fingerprint"] = eng->roadmap().record().fingerprint;
    reply(res, eng ? 200 : 503, body);
  });
  s.Get("/v1/roadmap", [this](const httplib::Request&, httplib::Response& res) {
    auto eng = engine();
    if (!eng) return replyError(res, 503, "not_ready", "the roadmap is still loading");
    reply(res, 200, eng->roadmapInfo());
  });
  s.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    auto eng = engine();
    res.set_content(metrics_.render(eng ? eng->roadmap().id() : "", in_flight_.load()),
                    "text/plain; version=0.0.4");
  });

  using Call = json (Engine::*)(const json&) const;
  auto query = [this](Call call) {
    return [this, call](const httplib::Request& req, httplib::Response& res) {
      std::shared_ptr<const Engine> eng = engine();  // this request keeps its roadmap until done
      if (!eng) return replyError(res, 503, "not_ready", "the roadmap is still loading");
      if (in_flight_.fetch_add(1) >= config_.max_in_flight) {
        in_flight_.fetch_sub(1);
        return replyError(res, 503, "overloaded",
                          "more than " + std::to_string(config_.max_in_flight) + " queries in flight; retry later");
      }
      struct Release {
        std::atomic<long>& n;
        ~Release() { n.fetch_sub(1); }
      } release{in_flight_};
      try {
        json request = parseRequestBody(req.body, eng->limits().max_json_depth);
        reply(res, 200, ((*eng).*call)(request));
      } catch (const ApiError& e) {
        replyError(res, e.status, e.code, e.what());
      }
    };
  };
  s.Post("/v1/fk", query(&Engine::fk));
  s.Post("/v1/plan", query(&Engine::plan));
  s.Post("/v1/ik", query(&Engine::ik));
}

}  // namespace roadmap::server
