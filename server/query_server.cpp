#include "roadmap/server/query_server.h"

#include <httplib.h>

#include <malloc.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "openapi_document.h"
#include "roadmap/server/http_status.h"
#include "roadmap/server/routes.h"
#include "roadmap/util/clock.h"
#include "roadmap/util/text.h"

namespace roadmap::server {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

// Invalid UTF-8 never reaches a message (they echo through printable()); `replace` is the last guard.
void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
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

// Bodies from this size on give their parsed memory back to the system once answered.
constexpr size_t kTrimAfterBodyBytes = size_t{1} << 20;

// The Content-Length the header checks accepted (0 when absent).
size_t declaredLength(const httplib::Request& req) {
  const std::string length = req.get_header_value("Content-Length");
  return length.empty() || length.size() > 18 || length.find_first_not_of("0123456789") != std::string::npos
             ? 0
             : static_cast<size_t>(std::stoull(length));
}

// The whole body, read now; the header checks bounded its declared length.
std::string readBody(const httplib::Request& req, const httplib::ContentReader& reader) {
  std::string body;
  body.reserve(declaredLength(req));
  const bool whole = reader([&](const char* data, size_t n) {
    body.append(data, n);
    return true;
  });
  if (!whole) throw RequestError(ErrorCode::BadRequest, "the request body ended before its declared Content-Length");
  return body;
}

// Per worker thread: when the request being served started, for the access log.
thread_local Clock::time_point t_started;
thread_local bool t_active = false;
// Per worker thread: the client of the request being served, from its token (refuseAccess).
thread_local std::string t_client;

}  // namespace

static OpenOptions openOptions(const ServerConfig& c) {
  OpenOptions open;
  open.verify_checksums = c.verify_checksums;
  open.threads = c.planner_threads;
  return open;
}

QueryServer::QueryServer(ServerConfig config)
    : config_(std::move(config)),
      http_(std::make_unique<httplib::Server>()),
      pool_(config_.planner_threads),
      scenes_(std::make_shared<SceneStore>(config_.scenes)),
      robots_(config_.data_dir, openOptions(config_), &pool_, config_.limits, scenes_),
      admission_(config_.max_in_flight, config_.max_queue, std::chrono::milliseconds(config_.queue_timeout_ms)),
      started_(Clock::now()),
      static_files_(config_.web_dir),
      access_(config_.auth_tokens.empty() ? AccessControl()
                                          : AccessControl(config_.auth_tokens, config_.scenes.max_scenes)) {
  if (config_.http_threads <= 0) config_.http_threads = config_.max_in_flight + config_.max_queue + 16;
  if (access_.enabled()) scenes_->divideAmong(access_.table()->writers);
  installRoutes();
}

std::string QueryServer::reloadAccess() {
  std::string outcome = access_.reload();
  if (access_.enabled()) scenes_->divideAmong(access_.table()->writers);
  return outcome;
}

std::string QueryServer::clientOf(const httplib::Request&) { return t_client; }

QueryServer::~QueryServer() = default;

static std::string joined(const std::vector<std::string>& lines, const std::string& none) {
  std::string out;
  for (const std::string& l : lines) out += (out.empty() ? "" : "; ") + l;
  return out.empty() ? none : out;
}

std::string QueryServer::reload() {
  std::vector<std::string> lines = robots_.refresh();
  std::optional<RobotStatus> default_robot = robots_.status("");
  if (default_robot && !default_robot->mapped && default_robot->ready) try {
      const auto eng = robots_.engine("");
      lines.push_back("robot " + default_robot->name + " (default): serving roadmap " + eng->roadmap().id());
    } catch (const RequestError& e) {
      lines.push_back(e.what());
    }
  return joined(lines, "no robot changed");
}

int QueryServer::bind() {
  int port = config_.port;
  if (port == 0) {
    port = http_->bind_to_any_port(config_.host);
    if (port <= 0) throw std::runtime_error("cannot bind " + config_.host + " to a free port");
  } else if (!http_->bind_to_port(config_.host, port)) {
    throw std::runtime_error("cannot bind " + config_.host + ":" + std::to_string(port) + ": " + std::strerror(errno) +
                             " (is another server on this port?)");
  }
  // cpp-httplib listens with a backlog of 5: a burst of connections (nginx opens one per request)
  // overflows it and the kernel drops their SYNs, which the clients retry only after a second.
  if (listen_socket_ >= 0) ::listen(listen_socket_, SOMAXCONN);
  return port;
}

void QueryServer::serve() { http_->listen_after_bind(); }
void QueryServer::stop() { http_->stop(); }

RouteMatch QueryServer::routeOf(const std::string& path) const {
  RouteMatch match = matchRoute(path);
  if (!match.route && !match.prefixed && static_files_.resolve(path)) match.route = findRoute("/");
  return match;
}

void QueryServer::serveStatic(const httplib::Request& req, httplib::Response& res) const {
  std::optional<StaticFile> file = static_files_.find(req.path);
  if (!file) return replyError(res, ErrorCode::NotFound, "no such file: " + req.path + " (is the viewer installed?)");
  res.status = 200;
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_content(file->body, file->content_type);
}

void QueryServer::installRoutes() {
  configureTransport();
  // Everything that can be refused from the headers alone is refused before the body is read.
  http_->set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    t_started = Clock::now();
    t_active = true;
    t_client.clear();
    res.set_header("X-Request-Id", requestId(req, ++request_counter_));
    // Range is ignored: every answer is the whole body, once, with 200. cpp-httplib 0.11.4 would build
    // one part per range, unmerged and unbounded (1,000 "0-" ranges in a 3 KB header: 600 MB). It parses
    // the header into the request before routing; the request is the connection's own, not const.
    const_cast<httplib::Request&>(req).ranges.clear();
    return refuseFromHeaders(req, res) ? httplib::Server::HandlerResponse::Handled
                                       : httplib::Server::HandlerResponse::Unhandled;
  });
  installErrorHandlers();
  http_->set_logger([this](const httplib::Request& req, const httplib::Response& res) { logRequest(req, res); });
  // Every path the header checks let through has a route (routeOf); one handler per method finds it,
  // so robot prefixes and the viewer's files need no pattern of their own.
  const BodyReader no_body = [] { return std::string(); };
  http_->Get("/.*",
             [this, no_body](const httplib::Request& req, httplib::Response& res) { dispatch(req, res, no_body); });
  http_->Delete("/.*",
                [this, no_body](const httplib::Request& req, httplib::Response& res) { dispatch(req, res, no_body); });
  // Bodies are read by the handler, after admission (readBody): a query waiting for a slot holds none. A body
  // left unread (a refusal) is read to its end and dropped, so that a request pipelined behind it is read
  // from its own first byte.
  auto withBody = [this](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
    bool read = false;
    dispatch(req, res, [&] {
      read = true;
      return readBody(req, reader);
    });
    if (!read) reader([](const char*, size_t) { return true; });
  };
  http_->Post("/.*", withBody);
  http_->Put("/.*", withBody);
}

void QueryServer::dispatch(const httplib::Request& req, httplib::Response& res, const BodyReader& body) {
  // A large body's document is freed in many small pieces that glibc keeps for later unless told.
  struct TrimAfterLargeBody {
    bool large;
    ~TrimAfterLargeBody() {
      if (large) malloc_trim(0);
    }
  } trim{declaredLength(req) > kTrimAfterBodyBytes};
  const RouteMatch match = routeOf(req.path);
  if (!match.route) return replyError(res, ErrorCode::NotFound, "no such endpoint: " + printable(req.path));
  switch (match.route->responder) {
    case Responder::Engine:
      return answer(match, req, res, body);
    case Responder::Health:
      return health(match, res);
    case Responder::Metrics:
      return metrics(res);
    case Responder::Batch:
      return batch(match, req, res, body);
    case Responder::Static:
      return serveStatic(req, res);
    case Responder::Robots:
      return listRobots(res);
    case Responder::Scenes:
      return scenes(match, req, res, body);
    case Responder::OpenApi:
      res.status = 200;
      return res.set_content(openApiDocument(), "application/json");
  }
}

void QueryServer::configureTransport() {
  httplib::Server& s = *http_;
  const int http_threads = config_.http_threads;
  s.new_task_queue = [http_threads] { return new httplib::ThreadPool(static_cast<size_t>(http_threads)); };
  s.set_payload_max_length(std::max(config_.max_body_bytes, config_.max_scene_body_bytes));  // per route: refuseBody
  s.set_read_timeout(config_.read_timeout_s, 0);
  s.set_write_timeout(config_.write_timeout_s, 0);
  s.set_keep_alive_timeout(config_.keep_alive_timeout_s);
  s.set_keep_alive_max_count(config_.keep_alive_max_requests);
  s.set_tcp_nodelay(true);
  // cpp-httplib's default sets SO_REUSEPORT, which lets a second server bind a port in use and take half
  // of its connections. SO_REUSEADDR alone still allows a restart over connections in TIME_WAIT.
  s.set_socket_options([this](int sock) {
    listen_socket_ = sock;
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
}

// Bytes that are not UTF-8 anywhere in the path or a header: refused, never echoed.
static bool refuseNonUtf8(const httplib::Request& req, httplib::Response& res) {
  if (!validUtf8(req.path)) {
    replyError(res, ErrorCode::InvalidPath, "the path is not valid UTF-8: " + printable(req.path));
    return true;
  }
  for (const auto& [name, value] : req.headers)
    if (!validUtf8(value) || !validUtf8(name)) {
      replyError(res, ErrorCode::InvalidHeader, "the header " + printable(name) + " is not valid UTF-8");
      return true;
    }
  return false;
}

bool QueryServer::refuseFromHeaders(const httplib::Request& req, httplib::Response& res) const {
  if (refuseNonUtf8(req, res)) return true;
  // Only the first of repeated lines would be checked (and another hop may read the last): a header
  // that says how to read the body must appear once.
  for (const char* name : {"Content-Length", "Content-Type", "Content-Encoding", "Transfer-Encoding"})
    if (req.get_header_value_count(name) > 1) {
      replyError(res, ErrorCode::InvalidHeader, std::string("more than one ") + name + " header");
      return true;
    }
  const RouteMatch match = routeOf(req.path);
  const Route* route = match.route;
  if (!route) {
    replyError(res, ErrorCode::NotFound, "no such endpoint: " + printable(req.path));
    return true;
  }
  std::optional<Method> method;
  std::string allow;
  for (Method m : allowedMethods(match)) {
    const std::string name = methodName(m);
    allow += (allow.empty() ? "" : ", ") + name + (m == Method::Get ? ", HEAD" : "");
    if (req.method == name || (m == Method::Get && req.method == "HEAD")) method = m;  // HEAD: GET without the body
  }
  if (!method) {
    res.set_header("Allow", allow);
    replyError(res, ErrorCode::MethodNotAllowed, printable(req.path) + " accepts " + allow + " only");
    return true;
  }
  if (refuseAccess(req, res, *route, *method)) return true;
  const bool scene = route->responder == Responder::Scenes;
  const size_t max_body = scene ? config_.max_scene_body_bytes : config_.max_body_bytes;
  return takesBody(*method) && refuseBody(req, res, max_body, scene && *method == Method::Put);
}

// Before the body is read: a request without the scope it needs is never read further.
bool QueryServer::refuseAccess(const httplib::Request& req, httplib::Response& res, const Route& route,
                               Method method) const {
  if (!access_.enabled() || route.responder == Responder::Static || route.responder == Responder::OpenApi) return false;
  const bool open = route.responder == Responder::Health || route.responder == Responder::Metrics;
  if (open && !config_.auth_health) return false;
  std::vector<std::string> given;
  for (size_t i = 0, n = req.get_header_value_count("Authorization"); i < n; ++i)
    given.push_back(req.get_header_value("Authorization", i));
  const bool writes = method == Method::Put || method == Method::Delete;
  AccessDecision d = access_.check(given, writes ? kWrite : kRead);
  if (d.status == 200) {
    t_client = std::move(d.client);
    return false;
  }
  if (d.status == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"roadmap\"");
  replyError(res, d.status == 401 ? ErrorCode::Unauthorized : ErrorCode::Forbidden, d.message);
  return true;
}

// The raw form of a scene upload: the body is a sensor's data, its metadata is this header's JSON.
constexpr const char* kSceneSource = "Scene-Source";
constexpr size_t kMaxSceneSourceBytes = 4096;

static std::string mediaType(const httplib::Request& req) {
  std::string type = lower(req.get_header_value("Content-Type"));
  std::string media = type.substr(0, type.find(';'));
  while (!media.empty() && media.back() == ' ') media.pop_back();
  return media;
}

// A POST body must be plain JSON of a declared, acceptable length (a scene's PUT also raw sensor data).
bool QueryServer::refuseBody(const httplib::Request& req, httplib::Response& res, size_t max_body, bool raw_ok) const {
  if (req.has_header("Transfer-Encoding")) {
    replyError(res, ErrorCode::LengthRequired,
               "chunked or other transfer encodings are not accepted; send Content-Length");
    return true;
  }
  std::string encoding = lower(req.get_header_value("Content-Encoding"));
  if (!encoding.empty() && encoding != "identity") {
    replyError(res, ErrorCode::UnsupportedContentEncoding,
               "request bodies must not be compressed (Content-Encoding: " + printable(encoding) + ")");
    return true;
  }
  const std::string type = lower(req.get_header_value("Content-Type"));
  const std::string media = mediaType(req);
  const bool raw = raw_ok && media == "application/octet-stream";
  if (media != "application/json" && !raw) {
    replyError(res, ErrorCode::UnsupportedMediaType,
               std::string("Content-Type must be application/json") + (raw_ok ? " or application/octet-stream" : "") +
                   (type.empty() ? std::string() : ", got " + printable(type)));
    return true;
  }
  const size_t sources = req.get_header_value_count(kSceneSource);
  if (raw_ok && (sources > 1 || (sources == 1) != raw)) {
    replyError(res, ErrorCode::InvalidHeader,
               raw ? "an application/octet-stream body needs exactly one Scene-Source header (its metadata as JSON)"
                   : "Scene-Source is for application/octet-stream bodies; a JSON body holds its metadata itself");
    return true;
  }
  if (raw && req.get_header_value(kSceneSource).size() > kMaxSceneSourceBytes) {
    replyError(res, ErrorCode::InvalidHeader,
               "Scene-Source holds more than " + std::to_string(kMaxSceneSourceBytes) + " bytes");
    return true;
  }
  if (!req.has_header("Content-Length")) {
    replyError(res, ErrorCode::LengthRequired, "a Content-Length header is required");
    return true;
  }
  const std::string length = req.get_header_value("Content-Length");
  const bool digits = !length.empty() && length.size() <= 18 &&
                      length.find_first_not_of("0123456789") == std::string::npos;  // no sign, no blanks
  if (!digits) {
    replyError(res, ErrorCode::InvalidHeader, "Content-Length must be a non-negative decimal integer");
    return true;
  }
  const unsigned long long n = std::stoull(length);
  if (n > max_body) {
    replyError(res, ErrorCode::PayloadTooLarge,
               "the body has " + length + " bytes, at most " + std::to_string(max_body) + " are accepted here");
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
    } catch (...) {}
    std::fprintf(stderr, "roadmap-server: internal error on %s %s: %s\n", printable(req.method).c_str(),
                 printable(req.path).c_str(), printable(what).c_str());
    replyError(res, ErrorCode::Internal, "internal error; see the server log");
  });
}

void QueryServer::logRequest(const httplib::Request& req, const httplib::Response& res) {
  double seconds = t_active ? std::chrono::duration<double>(Clock::now() - t_started).count() : 0.0;
  t_active = false;
  const RouteMatch match = routeOf(req.path);
  metrics_.observe(match.route ? match.route->path : "other", metricsRobot(match), res.status, seconds);
  std::string rid = res.get_header_value("X-Request-Id");
  std::fprintf(stderr, "%s %s %s %s %d %.3fms%s\n", utcNow().c_str(), rid.c_str(), printable(req.method, 16).c_str(),
               printable(req.path).c_str(), res.status, seconds * 1000.0,
               t_client.empty() ? "" : (" client=" + t_client).c_str());
  t_client.clear();
}

std::string QueryServer::metricsRobot(const RouteMatch& match) const {
  if (!match.route || !match.route->per_robot) return "";
  if (!match.prefixed) return robots_.defaultRobot();
  return robots_.holds(match.robot) ? match.robot : "";  // names the store lacks would be series without end
}

// Unprefixed: the default robot's health, in the fields it always had; prefixed adds the robot's own.
void QueryServer::health(const RouteMatch& match, httplib::Response& res) const {
  std::optional<RobotStatus> robot;
  if (match.prefixed) {
    if (!isValidRobotName(match.robot))
      return replyError(res, ErrorCode::RobotNotFound, std::string("no such robot: ") + kRobotNameRule);
    robot = robots_.status(match.robot);
    if (!robot && !robots_.defaultRobot().empty())
      return replyError(res, ErrorCode::RobotNotFound, "the store holds no robot named " + match.robot);
  } else {
    robot = robots_.status("");
  }
  // The default robot is mapped at start and on reload, so an unprefixed health waits for its mapping.
  const bool healthy = robot && robot->ready && (match.prefixed || robot->mapped);
  const bool unready = robot && !robot->ready && !robot->loading;
  json body = {{"ready", healthy},
               {"status", healthy   ? "ok"
                          : unready ? "unready"
                                    : "loading"},
               {"roadmap", robot && robot->roadmap ? json(robot->roadmap->id) : json(nullptr)},
               {"in_flight", admission_.inFlight()},
               {"queued", admission_.queued()},
               {"uptime_s", std::chrono::duration<double>(Clock::now() - started_).count()}};
  if (robot && robot->roadmap) body["fingerprint"] = robot->roadmap->fingerprint;
  if (unready) body["reason"] = robot->reason;
  if (robot && !robot->warning.empty()) body["warning"] = robot->warning;
  if (match.prefixed) {
    body["robot"] = robot ? robot->name : match.robot;
    body["mapped"] = robot && robot->mapped;
  }
  reply(res, healthy ? 200 : 503, body);
}

void QueryServer::listRobots(httplib::Response& res) const {
  const std::string default_robot = robots_.defaultRobot();
  if (default_robot.empty()) return replyError(res, ErrorCode::NotReady, "the roadmap is still loading");
  json list = json::array();
  for (const RobotStatus& r : robots_.statuses()) {
    json item = {{"name", r.name},
                 {"default", r.is_default},
                 {"roadmap", r.roadmap ? json(r.roadmap->id) : json(nullptr)},
                 {"fingerprint", r.roadmap ? json(r.roadmap->fingerprint) : json(nullptr)},
                 {"ready", r.ready},
                 {"mapped", r.mapped}};
    if (!r.ready) item["reason"] = r.reason;
    if (!r.warning.empty()) item["warning"] = r.warning;
    list.push_back(std::move(item));
  }
  reply(res, 200, {{"default_robot", default_robot}, {"robots", list}});
}

void QueryServer::metrics(httplib::Response& res) const {
  std::vector<RobotStatus> robots = robots_.statuses();
  std::string default_roadmap;
  for (const RobotStatus& r : robots)
    if (r.is_default && r.mapped) default_roadmap = r.roadmap->id;
  const std::string scenes =
      "# HELP roadmap_scene_bytes Memory of the uploaded scenes (docs/spec.md 12.2).\n# TYPE roadmap_scene_bytes "
      "gauge\n"
      "roadmap_scene_bytes " +
      std::to_string(scenes_->bytes()) +
      "\n"
      "# HELP roadmap_scenes_dropped_total Scenes dropped to keep the scene budget.\n"
      "# TYPE roadmap_scenes_dropped_total counter\nroadmap_scenes_dropped_total " +
      std::to_string(scenes_->dropped()) + "\n";
  res.set_content(metrics_.render(default_roadmap, admission_.inFlight()) + Metrics::renderRobots(robots) +
                      admission_.render() + scenes,
                  "text/plain; version=0.0.4");
}

std::shared_ptr<const Engine> QueryServer::engineFor(const RouteMatch& match, httplib::Response& res) {
  try {
    if (match.prefixed && !isValidRobotName(match.robot))
      throw RequestError(ErrorCode::RobotNotFound, std::string("no such robot: ") + kRobotNameRule);
    return robots_.engine(match.prefixed ? match.robot : "");
  } catch (const RequestError& e) {
    replyError(res, e.code, e.what());
    return nullptr;
  }
}

// On the connection's own thread: waits in the FIFO queue, or answers 503 with Retry-After at once.
AdmissionSlot QueryServer::admit(httplib::Response& res, const Deadline& bound) {
  double waited = 0;
  switch (admission_.acquire(&waited, bound)) {
    case Admission::Outcome::admitted:
      return AdmissionSlot(&admission_);
    case Admission::Outcome::queue_full:
      replyError(res, ErrorCode::Overloaded,
                 std::to_string(config_.max_in_flight) + " queries computing and " + std::to_string(config_.max_queue) +
                     " waiting (the queue is full); retry later");
      break;
    case Admission::Outcome::wait_expired:
      replyError(
          res, ErrorCode::Overloaded,
          "waited " + std::to_string(config_.queue_timeout_ms) + " ms in the queue without a free slot; retry later");
      break;
    case Admission::Outcome::gave_up:
      replyError(res, ErrorCode::DeadlineExceeded, clientClosedMessage("the query was not run"));
      break;
  }
  return AdmissionSlot();
}

ConnectionWatch::Handle QueryServer::watchClient(const httplib::Request& req) {
  return watch_.watch(req.remote_addr, req.remote_port, req.local_port);
}

// An engine route; POST queries take an admission slot (server/admission.h).
void QueryServer::answer(const RouteMatch& match, const httplib::Request& req, httplib::Response& res,
                         const BodyReader& body) {
  const Route& route = *match.route;
  std::shared_ptr<const Engine> eng = engineFor(match, res);  // this request keeps its roadmap until done
  if (!eng) return;
  RequestBounds bounds;
  bounds.arrived = t_started;
  bounds.client = clientOf(req);
  if (route.method == Method::Get) return reply(res, 200, ((*eng).*route.call)(nullptr, bounds));
  // A client that goes away stops its query, queued or computing (docs/spec.md 11.1).
  const ConnectionWatch::Handle client = watchClient(req);
  const Deadline bound = Deadline().cancelledBy(client.flag());
  AdmissionSlot slot = admit(res, bound);
  if (res.status == 503 || res.status == 504) return;
  if (bound.cancelled())
    return replyError(res, ErrorCode::DeadlineExceeded, clientClosedMessage("the query was not run"));
  try {
    // The query's deadline counts from its arrival: waiting for a slot and reading the body spend from it.
    bounds.outer = bound;
    json request = parseRequestBody(body(), eng->limits().max_json_depth, eng->limits().max_parsed_bytes);
    reply(res, 200, ((*eng).*route.call)(request, bounds));
  } catch (const RequestError& e) {
    if (e.code == ErrorCode::StoreDamaged)
      std::fprintf(stderr, "roadmap-server: %s\n", printable(e.what(), 1000).c_str());
    replyError(res, e.code, e.what());
  }
}

// Not admitted as a whole: each of its queries takes a slot like a single query (BatchSlots).
void QueryServer::batch(const RouteMatch& match, const httplib::Request& req, httplib::Response& res,
                        const BodyReader& body) {
  std::shared_ptr<const Engine> eng = engineFor(match, res);
  if (!eng) return;
  try {
    const ConnectionWatch::Handle client = watchClient(req);
    RequestBounds bounds;
    bounds.arrived = t_started;
    bounds.outer = Deadline().cancelledBy(client.flag());
    bounds.client = clientOf(req);
    json request = parseRequestBody(body(), eng->limits().max_json_depth, eng->limits().max_parsed_bytes);
    BatchSlots slots(admission_);
    BatchOutcome out = eng->planBatch(request, slots, bounds);
    for (const std::string& e : out.internal_errors)
      std::fprintf(stderr, "roadmap-server: internal error in %s\n", printable(e, 1000).c_str());
    if (out.overloaded > 0) res.set_header("Retry-After", "1");
    reply(res, 200, out.body);
  } catch (const RequestError& e) {
    replyError(res, e.code, e.what());
  }
}

// GET /v1/scenes/{name}?points=N: at most N of its cloud points (docs/http.md).
constexpr size_t kMaxSamplePoints = 100000;
static size_t samplePointsOf(const httplib::Request& req) {
  if (!req.has_param("points")) return 0;
  const std::string n = req.get_param_value("points");
  if (n.empty() || n.size() > 6 || n.find_first_not_of("0123456789") != std::string::npos ||
      std::stoul(n) > kMaxSamplePoints)
    throw RequestError(ErrorCode::InvalidField,
                       "points must be an integer in [0, " + std::to_string(kMaxSamplePoints) + "]");
  return std::stoul(n);
}

// /v1/scenes and /v1/scenes/{name} (docs/spec.md 12.2) of the route's robot. An upload parses and prepares
// its obstacles, as heavy as a query: it takes an admission slot; listing, reading and deleting do not.
void QueryServer::scenes(const RouteMatch& match, const httplib::Request& req, httplib::Response& res,
                         const BodyReader& read_body) {
  std::shared_ptr<const Engine> eng = engineFor(match, res);
  if (!eng) return;
  try {
    RequestBounds bounds;
    bounds.arrived = t_started;
    bounds.client = clientOf(req);
    if (!match.has_item) return reply(res, 200, eng->listScenes(bounds));
    if (req.method == "DELETE") return reply(res, 200, eng->deleteScene(match.item, bounds));
    if (req.method != "PUT") return reply(res, 200, eng->getScene(match.item, bounds, samplePointsOf(req)));
    const ConnectionWatch::Handle client = watchClient(req);
    const Deadline bound = Deadline().cancelledBy(client.flag());
    AdmissionSlot slot = admit(res, bound);
    if (res.status == 503 || res.status == 504) return;
    bounds.outer = bound;
    json answer;
    if (mediaType(req) == "application/octet-stream") {
      json source = parseRequestBody(req.get_header_value(kSceneSource), eng->limits().max_json_depth,
                                     eng->limits().max_parsed_bytes);
      const std::string raw = read_body();
      answer = eng->putScene(match.item, source, bounds, &raw);
    } else {
      json body = parseRequestBody(read_body(), eng->limits().max_json_depth, eng->limits().max_parsed_bytes);
      answer = eng->putScene(match.item, body, bounds);
    }
    reply(res, answer["replaced"].get<bool>() ? 200 : 201, answer);
  } catch (const RequestError& e) {
    replyError(res, e.code, e.what());
  }
}

}  // namespace roadmap::server
