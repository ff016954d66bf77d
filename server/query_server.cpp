#include "query_server.h"

#include <httplib.h>

#include <cctype>
#include <chrono>
#include <cstdio>

#include "http_status.h"
#include "roadmap/clock.h"
#include "routes.h"

namespace roadmap::server {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}
void replyError(httplib::Response& res, ErrorCode code, const std::string& message) {
  const int status = httpStatus(code);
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
      started_(Clock::now()) {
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

void QueryServer::installRoutes() {
  configureTransport();
  // Everything that can be refused from the headers alone is refused before the body is read.
  http_->set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    t_started = Clock::now();
    t_active = true;
    res.set_header("X-Request-Id", requestId(req, ++request_counter_));
    return refuseFromHeaders(req, res) ? httplib::Server::HandlerResponse::Handled
                                       : httplib::Server::HandlerResponse::Unhandled;
  });
  installErrorHandlers();
  http_->set_logger([this](const httplib::Request& req, const httplib::Response& res) { logRequest(req, res); });
  for (const Route& route : routes()) {
    httplib::Server::Handler handler = [this, &route](const httplib::Request& req, httplib::Response& res) {
      switch (route.responder) {
        case Responder::Engine: return answer(route, req, res);
        case Responder::Health: return health(res);
        case Responder::Metrics: return metrics(res);
      }
    };
    if (route.method == Method::Get) http_->Get(route.path, handler);
    else http_->Post(route.path, handler);
  }
}

void QueryServer::configureTransport() {
  httplib::Server& s = *http_;
  const int http_threads = config_.http_threads;
  s.new_task_queue = [http_threads] { return new httplib::ThreadPool(static_cast<size_t>(http_threads)); };
  s.set_payload_max_length(config_.max_body_bytes);
  s.set_read_timeout(config_.read_timeout_s, 0);
  s.set_write_timeout(config_.write_timeout_s, 0);
  s.set_keep_alive_timeout(config_.keep_alive_timeout_s);
  s.set_keep_alive_max_count(config_.keep_alive_max_requests);
  s.set_tcp_nodelay(true);
}

bool QueryServer::refuseFromHeaders(const httplib::Request& req, httplib::Response& res) const {
  const Route* route = findRoute(req.path);
  if (!route) {
    replyError(res, ErrorCode::NotFound, "no such endpoint: " + req.path);
    return true;
  }
  const std::string method = methodName(route->method);
  if (req.method != method) {
    res.set_header("Allow", method);
    replyError(res, ErrorCode::MethodNotAllowed, req.path + " accepts " + method + " only");
    return true;
  }
  return route->method == Method::Post && refuseBody(req, res);
}

// A POST body must be plain JSON of a declared, acceptable length.
bool QueryServer::refuseBody(const httplib::Request& req, httplib::Response& res) const {
  if (req.has_header("Transfer-Encoding")) {
    replyError(res, ErrorCode::LengthRequired,
               "chunked or other transfer encodings are not accepted; send Content-Length");
    return true;
  }
  std::string encoding = lower(req.get_header_value("Content-Encoding"));
  if (!encoding.empty() && encoding != "identity") {
    replyError(res, ErrorCode::UnsupportedContentEncoding,
               "request bodies must not be compressed (Content-Encoding: " + encoding + ")");
    return true;
  }
  std::string type = lower(req.get_header_value("Content-Type"));
  std::string media = type.substr(0, type.find(';'));
  while (!media.empty() && media.back() == ' ') media.pop_back();
  if (media != "application/json") {
    replyError(res, ErrorCode::UnsupportedMediaType,
               "Content-Type must be application/json" + (type.empty() ? std::string() : ", got " + type));
    return true;
  }
  if (!req.has_header("Content-Length")) {
    replyError(res, ErrorCode::LengthRequired, "a Content-Length header is required");
    return true;
  }
  const std::string length = req.get_header_value("Content-Length");
  char* end = nullptr;
  unsigned long long n = std::strtoull(length.c_str(), &end, 10);
  if (length.empty() || *end != '\0') {
    replyError(res, ErrorCode::InvalidHeader, "Content-Length is not a number");
    return true;
  }
  if (n > config_.max_body_bytes) {
    replyError(res, ErrorCode::PayloadTooLarge,
               "the body has " + length + " bytes, at most " + std::to_string(config_.max_body_bytes) + " are accepted");
    res.set_header("Connection", "close");
    return true;
  }
  return false;
}

void QueryServer::installErrorHandlers() {
  // httplib answers some errors itself (bad request line, body over the limit) with an empty body.
  http_->set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    ErrorCode code = res.status == 413   ? ErrorCode::PayloadTooLarge
                     : res.status == 404 ? ErrorCode::NotFound
                                         : ErrorCode::BadRequest;
    reply(res, res.status, errorBody(code, "the request was refused with HTTP status " + std::to_string(res.status)));
  });
  http_->set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    std::fprintf(stderr, "roadmap-server: internal error on %s %s: %s\n", req.method.c_str(), req.path.c_str(),
                 what.c_str());
    replyError(res, ErrorCode::Internal, "internal error; see the server log");
  });
}

void QueryServer::logRequest(const httplib::Request& req, const httplib::Response& res) {
  double seconds = t_active ? std::chrono::duration<double>(Clock::now() - t_started).count() : 0.0;
  t_active = false;
  const Route* route = findRoute(req.path);
  metrics_.observe(route ? route->path : "other", res.status, seconds);
  std::string rid = res.get_header_value("X-Request-Id");
  std::fprintf(stderr, "%s %s %s %s %d %.3fms\n", utcNow().c_str(), rid.c_str(), req.method.c_str(),
               req.path.c_str(), res.status, seconds * 1000.0);
}

void QueryServer::health(httplib::Response& res) const {
  auto eng = engine();
  json body = {{"ready", eng != nullptr},
               {"status", eng ? "ok" : "loading"},
               {"roadmap", eng ? json(eng->roadmap().id()) : json(nullptr)},
               {"in_flight", in_flight_.load()},
               {"uptime_s", std::chrono::duration<double>(Clock::now() - started_).count()}};
  if (eng) body["fingerprint"] = eng->roadmap().record().fingerprint;
  reply(res, eng ? 200 : 503, body);
}

void QueryServer::metrics(httplib::Response& res) const {
  auto eng = engine();
  res.set_content(metrics_.render(eng ? eng->roadmap().id() : "", in_flight_.load()), "text/plain; version=0.0.4");
}

// An engine route; POST queries count against max_in_flight.
void QueryServer::answer(const Route& route, const httplib::Request& req, httplib::Response& res) {
  std::shared_ptr<const Engine> eng = engine();  // this request keeps its roadmap until done
  if (!eng) return replyError(res, ErrorCode::NotReady, "the roadmap is still loading");
  if (route.method == Method::Get) return reply(res, 200, ((*eng).*route.call)(nullptr));
  if (in_flight_.fetch_add(1) >= config_.max_in_flight) {
    in_flight_.fetch_sub(1);
    return replyError(res, ErrorCode::Overloaded,
                      "more than " + std::to_string(config_.max_in_flight) + " queries in flight; retry later");
  }
  struct Release {
    std::atomic<long>& n;
    ~Release() { n.fetch_sub(1); }
  } release{in_flight_};
  try {
    json request = parseRequestBody(req.body, eng->limits().max_json_depth);
    reply(res, 200, ((*eng).*route.call)(request));
  } catch (const RequestError& e) {
    replyError(res, e.code, e.what());
  }
}

}  // namespace roadmap::server
