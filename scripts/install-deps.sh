#!/usr/bin/env bash
# Installs every build, test and tool dependency from Debian's packages.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config \
  libeigen3-dev libsqlite3-dev libcpp-httplib-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev libcli11-dev libnanoflann-dev libompl-dev \
  libnlopt-cxx-dev python3-matplotlib \
  sqlite3 curl nginx-light python3 python3-jsonschema >/dev/null
echo "install-deps: done"
