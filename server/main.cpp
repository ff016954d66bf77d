// roadmap-server: serves the newest complete roadmap of each robot of a store over HTTP.
#include <malloc.h>
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>

#include "roadmap/server/query_server.h"
#include "roadmap/util/command_line.h"

namespace {
using roadmap::CommandLine;
using roadmap::UsageError;
using roadmap::server::defaultWebDir;
using roadmap::server::QueryServer;
using roadmap::server::ServerConfig;
using roadmap::server::StaticFiles;

const char* kUsage =
    "usage: roadmap-server --data DIR [--host 127.0.0.1] [--port 8080] [--threads N] [options]\n"
    "  --data DIR             roadmap store (built by roadmap-build)\n"
    "  --host H --port P      listening address (default 127.0.0.1:8080; port 0: any free port)\n"
    "  --threads N            relaxation threads shared by all queries (default: every core)\n"
    "  --http-threads N       connections served at once (default max-in-flight + max-queue + 16)\n"
    "  --max-in-flight N      plan/ik/fk queries computed at once; beyond, they wait (default 8)\n"
    "  --max-queue N          queries waiting FIFO for a slot; beyond: 503 at once (default 128)\n"
    "  --queue-timeout-ms MS  longest wait in the queue, then 503 (default 60000)\n"
    "  --max-batch N          queries per POST /v1/plan/batch (default 64)\n"
    "  --max-batch-ms MS      a batch's whole time, queue waits included; then the rest answer\n"
    "                         deadline_exceeded (default 60000; keep it below the proxy's read timeout)\n"
    "  --max-batch-points N   trajectory points of all answers of one batch together (default 20000)\n"
    "  --max-body BYTES       request body limit (default 4194304)\n"
    "  --max-obstacles N      obstacles per query (default 64)\n"
    "  --max-points N         points of all point-cloud obstacles of one query (default 100000)\n"
    "  --field-voxel M        voxel of the point clouds' distance fields, metres (default 0: chosen per cloud)\n"
    "  --field-bytes N        memory of the distance fields of one query's (or scene's) clouds together;\n"
    "                         coarser voxels beyond, 0: no field\n"
    "                         (default 33554432)\n"
    "  --max-depth N          JSON nesting depth (default 32)\n"
    "  --max-parsed-mb MB     memory of one request body once parsed, estimated before it is (default 256)\n"
    "  --max-scene-points N --max-scene-obstacles N   one uploaded scene (default 1000000, 4096)\n"
    "  --max-scene-body BYTES body of PUT /v1/scenes/NAME (default 16777216)\n"
    "  --max-depth-pixels N   pixels of an uploaded depth image, points a PCD file declares (default 4194304)\n"
    "  --scene-budget-mb MB --max-scenes N   all scenes together (default 1024, 1024)\n"
    "  --timeout-ms MS        default query deadline (default 10000)\n"
    "  --max-timeout-ms MS    largest deadline a request may ask (default 60000)\n"
    "  --read-timeout S --write-timeout S --keep-alive-timeout S   socket timeouts (5, 10, 5)\n"
    "  --no-verify            skip the checksum pass over the shards at load\n"
    "  --port-file PATH       write the bound port to PATH once listening (for port 0)\n"
    "  --web DIR              the viewer's static files, served at / (default: the project's web/)\n"
    "  --auth-tokens FILE     access control: lines TOKEN CLIENT SCOPES (scopes read,write; '#' comments);\n"
    "                         every request but health, metrics and the viewer's files then needs\n"
    "                         Authorization: Bearer TOKEN (read: queries and GETs, write: PUT/DELETE of scenes).\n"
    "                         Scenes belong to their client; each writing client has an equal share of\n"
    "                         --scene-budget-mb and --max-scenes. Reread on SIGHUP (docs/http.md)\n"
    "  --auth-health          with --auth-tokens: health and metrics need the read scope too\n"
    "Every route but /metrics and /v1/robots also answers under /v1/robots/NAME/ for each robot of the\n"
    "store; unprefixed, for its default robot. The default robot is mapped at start, the others on first use.\n"
    "Signals: SIGHUP rechecks every robot (a rebuilt one is switched to, new robots appear) and rereads\n"
    "the token file (a bad one keeps the tokens in force), SIGTERM/SIGINT drain and exit 0.\n"
    "Safe for trusted clients only (no header-size limit, one thread per connection): in production run it\n"
    "behind scripts/serve.sh, which puts nginx in front (docs/deployment.md).\n";

// Written to a temporary name and renamed, so a reader never sees a partial number.
void writePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f || std::fprintf(f, "%d\n", port) < 0 || std::fclose(f) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot write the port file " + path);
}

ServerConfig configOf(const CommandLine& cl, const char* argv0) {
  if (!cl.has("data")) throw UsageError("--data DIR is required");
  ServerConfig c;
  c.data_dir = cl.str("data", "");
  c.host = cl.str("host", "127.0.0.1");
  c.port = static_cast<int>(cl.integer("port", 8080, 0, 65535));
  c.planner_threads = static_cast<int>(cl.integer("threads", 0, 0, 1024));
  c.http_threads = static_cast<int>(cl.integer("http-threads", 0, 1, 8192));
  c.max_in_flight = static_cast<int>(cl.integer("max-in-flight", 8, 1, 4096));
  c.max_queue = static_cast<int>(cl.integer("max-queue", 128, 0, 4096));
  c.queue_timeout_ms = static_cast<int>(cl.integer("queue-timeout-ms", 60000, 0, 3600000));
  c.limits.max_batch = static_cast<size_t>(cl.integer("max-batch", 64, 1, 4096));
  c.limits.max_batch_ms = cl.number("max-batch-ms", 60000, 1, 3.6e6);
  c.limits.max_batch_points = static_cast<size_t>(cl.integer("max-batch-points", 20000, 0, 100000000));
  c.max_body_bytes = static_cast<size_t>(cl.integer("max-body", 4 << 20, 64, 1ll << 30));
  c.limits.max_obstacles = static_cast<size_t>(cl.integer("max-obstacles", 64, 0, 100000));
  c.limits.max_points = static_cast<size_t>(cl.integer("max-points", 100000, 0, 100000000));
  c.scenes.max_points = static_cast<size_t>(cl.integer("max-scene-points", 1000000, 0, 100000000));
  c.scenes.max_obstacles = static_cast<size_t>(cl.integer("max-scene-obstacles", 4096, 0, 1000000));
  c.scenes.budget_bytes = static_cast<size_t>(cl.integer("scene-budget-mb", 1024, 1, 1 << 20)) << 20;
  c.scenes.max_scenes = static_cast<size_t>(cl.integer("max-scenes", 1024, 1, 1000000));
  c.max_scene_body_bytes = static_cast<size_t>(cl.integer("max-scene-body", 16ll << 20, 64, 1ll << 32));
  c.scenes.max_depth_pixels = static_cast<size_t>(cl.integer("max-depth-pixels", 1ll << 22, 1, 1ll << 28));
  c.limits.field_voxel_size = cl.number("field-voxel", 0, 0, roadmap::kFieldMaxVoxel);
  if (c.limits.field_voxel_size > 0 && c.limits.field_voxel_size < roadmap::kFieldMinVoxel)
    throw UsageError("--field-voxel must be 0 (automatic) or within [0.002, 0.064] m");
  c.limits.field_max_bytes = static_cast<size_t>(cl.integer("field-bytes", 32 << 20, 0, 1ll << 34));
  c.limits.max_json_depth = static_cast<int>(cl.integer("max-depth", 32, 2, 10000));
  c.limits.max_parsed_bytes = static_cast<size_t>(cl.integer("max-parsed-mb", 256, 1, 1 << 20)) << 20;
  c.limits.default_timeout_ms = cl.number("timeout-ms", 10000, 1, 3.6e6);
  c.limits.max_timeout_ms = cl.number("max-timeout-ms", 60000, 1, 3.6e6);
  c.read_timeout_s = static_cast<int>(cl.integer("read-timeout", 5, 1, 3600));
  c.write_timeout_s = static_cast<int>(cl.integer("write-timeout", 10, 1, 3600));
  c.keep_alive_timeout_s = static_cast<int>(cl.integer("keep-alive-timeout", 5, 1, 3600));
  c.verify_checksums = !cl.has("no-verify");
  c.web_dir = cl.has("web") ? cl.str("web", "") : defaultWebDir(argv0);
  if (cl.has("web") && !StaticFiles(c.web_dir).enabled())
    throw UsageError("--web " + c.web_dir + " is not a directory");
  c.auth_tokens = cl.str("auth-tokens", "");
  if (cl.has("auth-tokens") && c.auth_tokens.empty()) throw UsageError("--auth-tokens needs a file");
  c.auth_health = cl.has("auth-health");
  if (c.auth_health && c.auth_tokens.empty()) throw UsageError("--auth-health needs --auth-tokens FILE");
  if (c.limits.default_timeout_ms > c.limits.max_timeout_ms) throw UsageError("--timeout-ms exceeds --max-timeout-ms");
  return c;
}

// Loads the store's robots in the background: the port is open (and health answers) while they load.
void loadInBackground(QueryServer& server) {
  std::thread([&server] {
    try {
      std::fprintf(stderr, "roadmap-server: %s\n", server.reload().c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "roadmap-server: cannot load a roadmap: %s\n", e.what());
      std::exit(1);
    }
  }).detach();
}

// SIGHUP rechecks every robot; SIGTERM and SIGINT drain the in-flight requests and stop.
void handleSignals(QueryServer& server, sigset_t signals) {
  std::thread([&server, signals] {
    for (;;) {
      int sig = 0;
      if (sigwait(&signals, &sig) != 0) continue;
      if (sig == SIGHUP) {
        std::fprintf(stderr, "roadmap-server: SIGHUP: %s\n", server.reloadAccess().c_str());
        try {
          std::fprintf(stderr, "roadmap-server: SIGHUP: %s\n", server.reload().c_str());
        } catch (const std::exception& e) {
          std::fprintf(stderr, "roadmap-server: SIGHUP: reload failed, still serving the previous roadmaps: %s\n",
                       e.what());
        }
      } else {
        std::fprintf(stderr, "roadmap-server: %s: draining in-flight requests\n",
                     sig == SIGTERM ? "SIGTERM" : "SIGINT");
        server.stop();
        return;
      }
    }
  }).detach();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace roadmap;
  using namespace roadmap::server;
  return runTool("roadmap-server", kUsage, argc, argv, [&]() -> int {
    CommandLine cl(argc, argv,
                   {"data",
                    "host",
                    "port",
                    "threads",
                    "http-threads",
                    "max-in-flight",
                    "max-queue",
                    "queue-timeout-ms",
                    "max-batch",
                    "max-batch-ms",
                    "max-batch-points",
                    "max-body",
                    "max-obstacles",
                    "max-points",
                    "field-voxel",
                    "field-bytes",
                    "max-scene-points",
                    "max-scene-obstacles",
                    "max-scene-body",
                    "max-depth-pixels",
                    "scene-budget-mb",
                    "max-scenes",
                    "max-depth",
                    "max-parsed-mb",
                    "timeout-ms",
                    "max-timeout-ms",
                    "read-timeout",
                    "write-timeout",
                    "keep-alive-timeout",
                    "port-file",
                    "web",
                    "auth-tokens"},
                   {"no-verify", "auth-health"});
    ServerConfig c = configOf(cl, argv[0]);
    // A query runs on whichever HTTP thread took it; glibc would give each thread its own malloc arena and
    // keep every arena's freed memory (32 clients: +713 MB in 30 s). Two arenas shared by all: +67 MB.
    // MALLOC_ARENA_MAX in the environment still overrides this.
    if (!std::getenv("MALLOC_ARENA_MAX")) mallopt(M_ARENA_MAX, 2);

    // Signals go to one thread, which turns them into reload and stop calls.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGHUP);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGINT);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    signal(SIGPIPE, SIG_IGN);

    QueryServer server(c);
    int port = server.bind();
    std::fprintf(stderr, "roadmap-server: listening on %s:%d, loading %s\n", c.host.c_str(), port, c.data_dir.c_str());
    std::fprintf(stderr, "roadmap-server: viewer %s\n",
                 c.web_dir.empty() ? "not installed (no web directory)" : ("at / from " + c.web_dir).c_str());
    std::fprintf(stderr, "roadmap-server: %s\n", server.describeAccess().c_str());
    if (cl.has("port-file")) writePortFile(cl.str("port-file", ""), port);
    loadInBackground(server);
    handleSignals(server, signals);
    server.serve();
    std::fprintf(stderr, "roadmap-server: stopped\n");
    std::fflush(stderr);
    std::_Exit(0);  // detached threads may still hold the roadmap; nothing left to flush
  });
}
