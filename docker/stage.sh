#!/usr/bin/env bash
# Lays out what the runtime image holds, under DEST/opt/roadmap, from a source tree and its build tree.
# Used by both ways of building the image (docker/Dockerfile, scripts/image.sh --prebuilt), so the two agree.
#   docker/stage.sh SRC BUILD DEST
set -euo pipefail
SRC="$1" BUILD="$2" DEST="$3/opt/roadmap"
WEB="$DEST/build/share/continuum-roadmap/web"  # where roadmap-server looks: ../share/continuum-roadmap/web from its directory
mkdir -p "$DEST"/build/{builder,server,bench} "$DEST"/{scripts,docker,fleet} "$WEB"
cp "$BUILD/builder/roadmap-build" "$DEST/build/builder/"
cp "$BUILD/server/roadmap-server" "$BUILD/server/roadmap-query" "$DEST/build/server/"
cp "$BUILD/bench/roadmap-bench" "$DEST/build/bench/"
cp "$SRC/scripts/serve.sh" "$DEST/scripts/"
cp "$SRC/docker/nginx.conf" "$SRC/docker/edge.conf" "$SRC/docker/healthcheck.sh" "$SRC/docker/build-fleet.sh" "$DEST/docker/"
cp "$SRC"/deploy/fleet/*.json "$DEST/fleet/"
cp "$SRC"/web/*.html "$SRC"/web/*.js "$SRC"/web/*.css "$WEB/"
mkdir -p "$WEB/node_modules/three/examples"
cp -r "$SRC/web/node_modules/three/build" "$WEB/node_modules/three/"
cp -r "$SRC/web/node_modules/three/examples/jsm" "$WEB/node_modules/three/examples/"
