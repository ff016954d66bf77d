#!/usr/bin/env bash
# Installs every build, test and tool dependency from Debian's packages, and the pinned npm packages
# of the viewer (web/: three.js) and of its browser test (tests/browser/: playwright-core).
#   scripts/install-deps.sh [--build-only]
# --build-only: what building the executables and the viewer needs, nothing for tests (the image's build stage).
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
build_packages=(build-essential cmake pkg-config python3
  libeigen3-dev libsqlite3-dev libcpp-httplib-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev libcli11-dev
  libnanoflann-dev libompl-dev libglpk-dev libnlopt-cxx-dev)
# The container test (tests/container/) also needs docker.io and debootstrap; the manifest test python3-yaml;
# the fuzz targets (scripts/fuzz.sh) clang with libFuzzer and the sanitizer runtimes, llvm-14 the symbolizer;
# the style checks clang-format and clang-tidy (14).
test_packages=(python3-matplotlib sqlite3 curl iproute2 nginx-light python3 python3-jsonschema python3-yaml
  python3-pip python3-setuptools python3-wheel python3-venv chromium docker.io debootstrap
  clang-14 libclang-rt-14-dev llvm-14 clang-format-14 clang-tidy-14)
npm_dirs=(web tests/browser)
if [ "${1:-}" = --build-only ]; then
  test_packages=() npm_dirs=(web)
fi
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${build_packages[@]}" "${test_packages[@]}" >/dev/null
# Node.js: Debian's unless the machine has one already (any version >= 18).
if ! command -v npm >/dev/null; then
  $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
for dir in "${npm_dirs[@]}"; do
  (cd "$dir" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
done
echo "install-deps: done"
