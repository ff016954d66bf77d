#!/usr/bin/env bash
# Installs every build, test and tool dependency from Debian's packages, and the pinned npm packages
# of the viewer (web/: three.js) and of its browser test (tests/browser/: playwright-core).
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config \
  libeigen3-dev libsqlite3-dev libcpp-httplib-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev libcli11-dev libnanoflann-dev libompl-dev libglpk-dev \
  libnlopt-cxx-dev python3-matplotlib \
  sqlite3 curl iproute2 nginx-light python3 python3-jsonschema \
  python3-pip python3-setuptools python3-wheel python3-venv chromium >/dev/null
# Node.js: Debian's unless the machine has one already (any version >= 18).
if ! command -v npm >/dev/null; then
  $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
for dir in web tests/browser; do
  (cd "$dir" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
done
echo "install-deps: done"
