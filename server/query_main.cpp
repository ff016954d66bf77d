// roadmap-query: one request on stdin, the server's answer body on stdout, no server.
#include <cstdio>
#include <iostream>
#include <iterator>

#include "roadmap/api/engine.h"
#include "roadmap/server/routes.h"
#include "roadmap/server/store_robots.h"
#include "roadmap/util/command_line.h"
#include "roadmap/util/text.h"

namespace {

// The newest complete roadmap of `robot` ("": the store's default robot), or the server's error for it.
std::shared_ptr<const roadmap::Roadmap> openRobot(const std::string& store, std::string robot,
                                                  const roadmap::OpenOptions& open) {
  using namespace roadmap;
  if (robot.empty()) robot = server::readStoreRobots(store).default_robot;
  if (!isValidRobotName(robot))
    throw RequestError(ErrorCode::RobotNotFound, std::string("no such robot: ") + server::kRobotNameRule);
  Catalog catalog(store, false);
  std::optional<RoadmapRecord> newest = server::newestOfRobot(catalog, robot);
  if (!newest) {
    for (const server::StoreRobot& r : server::readStoreRobots(store).robots)
      if (r.name == robot)
        throw RequestError(ErrorCode::RobotUnready,
                           "robot " + robot + " is unready: no complete roadmap for this robot in the store");
    throw RequestError(ErrorCode::RobotNotFound, "the store holds no robot named " + robot);
  }
  try {
    return Roadmap::open(store, *newest, open);
  } catch (const std::exception& e) {
    throw RequestError(ErrorCode::RobotUnready,
                       "robot " + robot + " is unready: roadmap " + newest->id + " cannot be mapped: " + e.what());
  }
}
const char* kUsage =
    "usage: roadmap-query --data DIR [--robot NAME] [--endpoint NAME] [--threads N] [--max-batch N]\n"
    "                     [--max-batch-ms MS] [--max-batch-points N] [--no-verify]\n"
    "  --robot NAME     the robot of the store to answer for (default: the store's default robot), as\n"
    "                   /v1/robots/NAME/... of the server\n"
    "  --endpoint NAME  an engine route of the server: plan (default), ik, fk, reach, roadmap or batch\n"
    "                   (POST /v1/plan/batch, every query admitted at once)\n"
    "  --max-batch N    queries per batch (default 64, as the server)\n"
    "  --max-batch-ms MS, --max-batch-points N   a batch's total time and trajectory points (60000,\n"
    "                   20000, as the server)\n"
    "  reads the request JSON on stdin (not for roadmap) and prints the answer body the server's\n"
    "  route would give; exit status 0 for an answer, 1 for an error answer (the server's error\n"
    "  body, also for a store found damaged while answering), 2 for a bad command line.\n";
}  // namespace

int main(int argc, char** argv) {
  using namespace roadmap;
  return runTool("roadmap-query", kUsage, argc, argv, [&]() -> int {
    CommandLine cl(argc, argv,
                   {"data", "robot", "endpoint", "threads", "max-batch", "max-batch-ms", "max-batch-points"},
                   {"no-verify"});
    if (!cl.has("data")) throw UsageError("--data DIR is required");
    const server::Route* route = server::findToolRoute(cl.str("endpoint", "plan"));
    if (!route) throw UsageError("--endpoint must be one of " + server::toolNames());
    int threads = static_cast<int>(cl.integer("threads", 0, 0, 1024));
    EngineLimits limits;
    limits.max_batch = static_cast<size_t>(cl.integer("max-batch", 64, 1, 4096));
    limits.max_batch_ms = cl.number("max-batch-ms", limits.max_batch_ms, 1, 3.6e6);
    limits.max_batch_points = static_cast<size_t>(cl.integer("max-batch-points", 20000, 0, 100000000));
    OpenOptions open;
    open.verify_checksums = !cl.has("no-verify");
    open.threads = threads;
    nlohmann::json answer;
    int status = 0;
    try {
      std::shared_ptr<const Roadmap> rm =
          openRobot(cl.str("data", ""), cl.has("robot") ? cl.str("robot", "") : "", open);
      ThreadPool pool(threads);
      Engine engine(rm, &pool, limits);
      const RequestBounds bounds;  // the request arrives now: its deadline counts from here
      nlohmann::json req;          // GET routes take no body
      if (route->method == server::Method::Post) {
        std::string body((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
        req = parseRequestBody(body, limits.max_json_depth, limits.max_parsed_bytes);
      }
      if (route->responder == server::Responder::Batch) {
        AlwaysAdmitted slots;
        BatchOutcome out = engine.planBatch(req, slots, bounds);
        for (const std::string& e : out.internal_errors)
          std::fprintf(stderr, "roadmap-query: internal error in %s\n", printable(e, 1000).c_str());
        answer = std::move(out.body);
      } else {
        answer = (engine.*(route->call))(req, bounds);
      }
    } catch (const RequestError& e) {
      answer = errorBody(e.code, e.what());
      status = 1;
    }
    std::cout << answer.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return status;
  });
}
