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
# Swarm numbers a replicated job's slots from 0, and renders {{.Task.Slot}} of slot 0 as the node's id (as for
# a global task): anything not a number is slot 0.
case "${SLOT:-}" in '' | *[!0-9]*) SLOT=0 ;; esac
robot="${robots[$((SLOT % ${#robots[@]}))]}"
echo "build-fleet: slot $SLOT builds $robot" >&2
# BUILD_FLAGS: extra roadmap-build flags (a small discretization for tests), split on spaces.
# Each description is a robot of the store, named after its file (docs/spec.md 12.3); --keep counts per robot.
name="$(basename "$robot" .json)"
exec /opt/roadmap/build/builder/roadmap-build --out "${DATA:-/data}" --robot "$robot" --name "$name" --if-missing \
  --keep 2 ${BUILD_FLAGS:-}
