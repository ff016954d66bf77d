#!/usr/bin/env bash
# The default deployment, in the foreground: Debian's nginx (docker/nginx.conf) on HOST:PORT in front of
# one roadmap-server on a loopback port of its own choosing, from an existing build and store.
#   BUILD=build DATA=data HOST=127.0.0.1 PORT=8080 scripts/serve.sh [extra roadmap-server flags]
# SIGTERM/SIGINT: nginx stops accepting and finishes what it has, then the server drains; exit 0.
# SIGHUP: the server reloads the newest complete roadmap and its token file, nginx re-reads its configuration.
# Other settings (env): THREADS, MAX_IN_FLIGHT, MAX_QUEUE, QUEUE_TIMEOUT_MS, TIMEOUT_MS, MAX_TIMEOUT_MS,
# MAX_BATCH_MS, MAX_BODY, MAX_SCENE_BODY, PER_CLIENT (connections per client address), SCENE_UPLOADS,
# SCENE_UPLOADS_PER_CLIENT, LARGE_BODIES, LARGE_BODIES_PER_CLIENT, BODY_TIMEOUT_S, AUTH_TOKENS (a token
# file: access control, --auth-tokens), AUTH_HEALTH=1 (health and metrics need a token too), NGINX, RUN_DIR.
# See docs/deployment.md.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${BUILD:-$ROOT/build}"
DATA="${DATA:-$ROOT/data}"
HOST="${HOST:-127.0.0.1}"
PORT="${PORT:-8080}"
MAX_IN_FLIGHT="${MAX_IN_FLIGHT:-$(nproc)}"  # one computing query per core: more only slows each down
MAX_QUEUE="${MAX_QUEUE:-128}"
QUEUE_TIMEOUT_MS="${QUEUE_TIMEOUT_MS:-60000}"
MAX_TIMEOUT_MS="${MAX_TIMEOUT_MS:-60000}"
TIMEOUT_MS="${TIMEOUT_MS:-$((MAX_TIMEOUT_MS < 10000 ? MAX_TIMEOUT_MS : 10000))}"  # the server's default, within the max
MAX_BATCH_MS="${MAX_BATCH_MS:-$MAX_TIMEOUT_MS}"  # a batch's whole time, queue waits included
MAX_BODY="${MAX_BODY:-4194304}"
MAX_SCENE_BODY="${MAX_SCENE_BODY:-16777216}"
PER_CLIENT="${PER_CLIENT:-512}"
AUTH_TOKENS="${AUTH_TOKENS:-}"
AUTH_HEALTH="${AUTH_HEALTH:-}"
# Bodies waiting in nginx's files at once: scene uploads, and other bodies over 60,000 bytes (docs/deployment.md).
SCENE_UPLOADS="${SCENE_UPLOADS:-32}"
SCENE_UPLOADS_PER_CLIENT="${SCENE_UPLOADS_PER_CLIENT:-4}"
LARGE_BODIES="${LARGE_BODIES:-64}"
LARGE_BODIES_PER_CLIENT="${LARGE_BODIES_PER_CLIENT:-16}"
BODY_TIMEOUT_S="${BODY_TIMEOUT_S:-5}"  # the longest pause between two reads of a body
CONTROL_CONNS=16
NGINX="${NGINX:-$(command -v nginx || echo /usr/sbin/nginx)}"
TEMPLATE="${TEMPLATE:-$ROOT/docker/nginx.conf}"
SERVER="$BUILD/server/roadmap-server"

log() { echo "serve: $*" >&2; }
[ -x "$SERVER" ] || { log "no roadmap-server at $SERVER (set BUILD)"; exit 2; }
[ -x "$NGINX" ] || { log "no nginx at $NGINX (scripts/install-deps.sh installs nginx-light)"; exit 2; }
[ -d "$DATA" ] || { log "no store at $DATA (set DATA; roadmap-build --out DIR builds one)"; exit 2; }

# Every limit passed on is checked here, with the server's own bounds, before anything starts.
need_int() {  # NAME VALUE MIN MAX
  case "$2" in '' | *[!0-9]*) log "$1=$2 is not a non-negative integer"; exit 2 ;; esac
  if [ "$2" -lt "$3" ] || [ "$2" -gt "$4" ]; then log "$1=$2 must lie in [$3, $4]"; exit 2; fi
}
need_int MAX_IN_FLIGHT "$MAX_IN_FLIGHT" 1 4096
need_int MAX_QUEUE "$MAX_QUEUE" 0 4096
need_int QUEUE_TIMEOUT_MS "$QUEUE_TIMEOUT_MS" 0 3600000
need_int MAX_TIMEOUT_MS "$MAX_TIMEOUT_MS" 1 3600000
need_int TIMEOUT_MS "$TIMEOUT_MS" 1 "$MAX_TIMEOUT_MS"
need_int MAX_BATCH_MS "$MAX_BATCH_MS" 1 3600000
need_int MAX_BODY "$MAX_BODY" 64 1073741824
need_int MAX_SCENE_BODY "$MAX_SCENE_BODY" 64 4294967296
need_int PER_CLIENT "$PER_CLIENT" 1 4096
need_int SCENE_UPLOADS "$SCENE_UPLOADS" 1 4096
need_int SCENE_UPLOADS_PER_CLIENT "$SCENE_UPLOADS_PER_CLIENT" 1 "$SCENE_UPLOADS"
need_int LARGE_BODIES "$LARGE_BODIES" 1 4096
need_int LARGE_BODIES_PER_CLIENT "$LARGE_BODIES_PER_CLIENT" 1 "$LARGE_BODIES"
need_int BODY_TIMEOUT_S "$BODY_TIMEOUT_S" 1 60
[ -z "${THREADS:-}" ] || need_int THREADS "$THREADS" 0 1024
[ -z "$AUTH_TOKENS" ] || [ -r "$AUTH_TOKENS" ] || { log "AUTH_TOKENS=$AUTH_TOKENS is not a readable file"; exit 2; }
case "$AUTH_HEALTH" in '' | 0) AUTH_HEALTH="" ;; 1) [ -n "$AUTH_TOKENS" ] || { log "AUTH_HEALTH=1 needs AUTH_TOKENS"; exit 2; } ;;
  *) log "AUTH_HEALTH=$AUTH_HEALTH must be 1 or 0"; exit 2 ;; esac

RUN_DIR="${RUN_DIR:-$(mktemp -d /tmp/roadmap-serve.XXXXXX)}"
mkdir -p "$RUN_DIR"/{body,proxy,fastcgi,uwsgi,scgi}
USER_LINE=""
if [ "$(id -u)" = 0 ]; then  # nginx workers drop root; they only need the temp directories
  USER_LINE="user nobody nogroup;"
  chown nobody "$RUN_DIR"/{body,proxy,fastcgi,uwsgi,scgi}
  chmod 755 "$RUN_DIR"
fi

query_conns=$((MAX_IN_FLIGHT + MAX_QUEUE + 32))  # beyond the queue: the server refuses at once itself
# nginx never cuts off an answer the server may still give: a query waits at most the queue timeout and
# then runs at most its deadline; a batch ends within MAX_BATCH_MS.
longest_ms=$((QUEUE_TIMEOUT_MS + MAX_TIMEOUT_MS > MAX_BATCH_MS ? QUEUE_TIMEOUT_MS + MAX_TIMEOUT_MS : MAX_BATCH_MS))
read_timeout_s=$((longest_ms / 1000 + 10))
server_pid="" nginx_pid="" stopping=0
cleanup() { rm -rf "$RUN_DIR"; }
trap cleanup EXIT

"$SERVER" --data "$DATA" --host 127.0.0.1 --port 0 --port-file "$RUN_DIR/upstream.port" \
  --http-threads $((query_conns + CONTROL_CONNS + 8)) --max-in-flight "$MAX_IN_FLIGHT" --max-queue "$MAX_QUEUE" \
  --queue-timeout-ms "$QUEUE_TIMEOUT_MS" --timeout-ms "$TIMEOUT_MS" --max-timeout-ms "$MAX_TIMEOUT_MS" \
  --max-batch-ms "$MAX_BATCH_MS" --max-body "$MAX_BODY" --max-scene-body "$MAX_SCENE_BODY" \
  ${THREADS:+--threads "$THREADS"} ${AUTH_TOKENS:+--auth-tokens "$AUTH_TOKENS"} ${AUTH_HEALTH:+--auth-health} "$@" &
server_pid=$!
for _ in $(seq 200); do
  [ -s "$RUN_DIR/upstream.port" ] && break
  kill -0 "$server_pid" 2>/dev/null || { wait "$server_pid" || exit $?; exit 1; }
  sleep 0.05
done
[ -s "$RUN_DIR/upstream.port" ] || { log "roadmap-server did not bind"; kill -TERM "$server_pid"; exit 1; }
upstream="127.0.0.1:$(cat "$RUN_DIR/upstream.port")"

sed -e "s|@USER@|$USER_LINE|" -e "s|@RUN@|$RUN_DIR|g" -e "s|@LISTEN@|$HOST:$PORT|" -e "s|@UPSTREAM@|$upstream|g" \
    -e "s|@QUERY_CONNS@|$query_conns|" -e "s|@CONTROL_CONNS@|$CONTROL_CONNS|" -e "s|@PER_CLIENT@|$PER_CLIENT|g" \
    -e "s|@MAX_BODY@|$MAX_BODY|g" -e "s|@MAX_SCENE_BODY@|$MAX_SCENE_BODY|g" -e "s|@READ_TIMEOUT@|${read_timeout_s}s|" \
    -e "s|@SCENE_UPLOADS@|$SCENE_UPLOADS|g" -e "s|@SCENE_UPLOADS_PER_CLIENT@|$SCENE_UPLOADS_PER_CLIENT|g" \
    -e "s|@LARGE_BODIES@|$LARGE_BODIES|g" -e "s|@LARGE_BODIES_PER_CLIENT@|$LARGE_BODIES_PER_CLIENT|g" \
    -e "s|@BODY_TIMEOUT@|${BODY_TIMEOUT_S}s|" "$TEMPLATE" >"$RUN_DIR/nginx.conf"
if grep -q "@[A-Z_]*@" "$RUN_DIR/nginx.conf"; then log "unreplaced placeholder in $TEMPLATE"; kill -TERM "$server_pid"; exit 1; fi

"$NGINX" -p "$RUN_DIR" -c "$RUN_DIR/nginx.conf" -e stderr -g "daemon off;" &
nginx_pid=$!
log "nginx on $HOST:$PORT -> roadmap-server on $upstream (pids $nginx_pid, $server_pid), store $DATA"

# SIGTERM: nginx first (graceful: no new connections, its requests finish), then the server drains.
stop() {
  [ "$stopping" = 0 ] || return 0
  stopping=1
  log "stopping: nginx finishes its requests, then roadmap-server drains"
  kill -QUIT "$nginx_pid" 2>/dev/null || true
}
reload() {
  log "SIGHUP: reloading the roadmap, the token file and the nginx configuration"
  kill -HUP "$server_pid" "$nginx_pid" 2>/dev/null || true
}
trap stop TERM INT
trap reload HUP

# Until both have exited. One that exits on its own (not after stop) stops the other and fails the script.
server_rc="" nginx_rc=""
while [ -z "$server_rc" ] || [ -z "$nginx_rc" ]; do
  pids=()
  [ -n "$server_rc" ] || pids+=("$server_pid")
  [ -n "$nginx_rc" ] || pids+=("$nginx_pid")
  done_pid="" rc=0
  wait -n -p done_pid "${pids[@]}" || rc=$?
  [ -n "${done_pid:-}" ] || continue  # a signal interrupted the wait
  if [ "$done_pid" = "$server_pid" ]; then server_rc=$rc; else nginx_rc=$rc; fi
  if [ "$stopping" = 0 ]; then
    stopping=2
    log "pid $done_pid exited on its own (status $rc); stopping the other"
  fi
  # A server gone on its own leaves nginx nothing to finish: SIGTERM, which also reaches an nginx that has not
  # installed its handlers yet (a background command starts with SIGQUIT ignored, so a QUIT sent then is lost).
  if [ -z "$nginx_rc" ]; then
    if [ "$stopping" = 2 ]; then kill -TERM "$nginx_pid" 2>/dev/null || true; else kill -QUIT "$nginx_pid" 2>/dev/null || true; fi
  fi
  [ -n "$server_rc" ] || [ -z "$nginx_rc" ] || kill -TERM "$server_pid" 2>/dev/null || true
done
if [ "$stopping" = 1 ] && [ "$server_rc" = 0 ]; then log "stopped"; exit 0; fi
log "exited abnormally (roadmap-server status $server_rc, nginx status $nginx_rc)"
exit 1
