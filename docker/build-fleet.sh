#!/usr/bin/env bash
# One task of the fleet build job (docker/stack.yaml, deploy/k8s/fleet-build-job.yaml): builds the robot
# description number SLOT (the task's slot or completion index) of FLEET_DIR into the store, unless the store
# already has a complete roadmap of it. Descriptions are taken in name order, SLOT modulo their count, so
# N consecutive slots (from 0 or from 1) build each of N descriptions once.
set -euo pipefail
FLEET_DIR="${FLEET_DIR:-/opt/roadmap/fleet}"
shopt -s nullglob
robots=("$FLEET_DIR"/*.json)
[ "${#robots[@]}" -gt 0 ] || { echo "build-fleet: no robot descriptions (*.json) in $FLEET_DIR" >&2; exit 2; }
case "${SLOT:-}" in '' | *[!0-9]*) echo "build-fleet: SLOT must be a non-negative integer" >&2; exit 2 ;; esac
robot="${robots[$((SLOT % ${#robots[@]}))]}"
echo "build-fleet: slot $SLOT builds $robot" >&2
# BUILD_FLAGS: extra roadmap-build flags (a small discretization for tests), split on spaces.
exec /opt/roadmap/build/builder/roadmap-build --out "${DATA:-/data}" --robot "$robot" --if-missing ${BUILD_FLAGS:-}
