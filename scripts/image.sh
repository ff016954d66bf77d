#!/usr/bin/env bash
# Builds the container image (docker/Dockerfile) into the local engine, making the debian:bookworm base with
# debootstrap first when the engine has none (no registry needed).
#   scripts/image.sh [--prebuilt BUILD_DIR] [--tag NAME] [--ca FILE]
# Default: the whole multi-stage build from the sources. --prebuilt: the fast way, the runtime stage fed with
# the executables of BUILD_DIR and the viewer of this tree (built on Debian 12, as the image is).
# --ca FILE: an extra CA bundle for npm (an inspecting proxy), passed as a BuildKit secret, never in a layer.
# Env: DOCKER (client, default docker), MIRROR (debootstrap's mirror, default this machine's apt mirror),
# BASE_CACHE (where the debootstrap tarball is kept between runs, default build/container/).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TAG=continuum-roadmap:latest PREBUILT="" CA=""
while [ $# -gt 0 ]; do
  case "$1" in
    --prebuilt) PREBUILT="$(cd "$2" && pwd)"; shift 2 ;;
    --tag) TAG="$2"; shift 2 ;;
    --ca) CA="$2"; shift 2 ;;
    *) echo "image: unknown argument $1 (usage: scripts/image.sh [--prebuilt BUILD_DIR] [--tag NAME] [--ca FILE])" >&2; exit 2 ;;
  esac
done
DOCKER="${DOCKER:-docker}"
log() { echo "image: $*" >&2; }

# BuildKit (for the secret and for skipping the stage not used): buildx if the client has it, else Debian's
# docker.io client, which has BuildKit built in.
if $DOCKER buildx version >/dev/null 2>&1; then
  build=($DOCKER buildx build --load)
elif [ -x /usr/bin/docker ] && DOCKER_BUILDKIT=1 /usr/bin/docker build --help 2>/dev/null | grep -q -- --secret; then
  build=(env DOCKER_BUILDKIT=1 /usr/bin/docker build)
else
  log "no BuildKit client: install docker-buildx or Debian's docker.io"; exit 2
fi

if ! $DOCKER image inspect debian:bookworm >/dev/null 2>&1; then
  BASE_CACHE="${BASE_CACHE:-$ROOT/build/container}"
  tarball="$BASE_CACHE/debian-bookworm-minbase.tar"
  if [ ! -s "$tarball" ]; then
    MIRROR="${MIRROR:-$(sed -n 's/^URIs: *\(http[^ ]*debian\)$/\1/p; s/^deb \(http[^ ]*debian\) bookworm .*/\1/p' \
      /etc/apt/sources.list.d/*.sources /etc/apt/sources.list 2>/dev/null | head -1 || true)}"
    MIRROR="${MIRROR:-http://deb.debian.org/debian}"
    command -v debootstrap >/dev/null || { log "no debootstrap (scripts/install-deps.sh installs it)"; exit 2; }
    rootfs="$(mktemp -d "${TMPDIR:-/tmp}/bookworm-rootfs.XXXXXX")"
    log "making debian:bookworm with debootstrap from $MIRROR"
    start=$SECONDS
    debootstrap --variant=minbase bookworm "$rootfs" "$MIRROR" >"$rootfs.log" 2>&1 \
      || { tail -20 "$rootfs.log" >&2; rm -rf "$rootfs"; exit 1; }
    rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/*
    mkdir -p "$BASE_CACHE"
    tar -C "$rootfs" -cf "$tarball.tmp" . && mv "$tarball.tmp" "$tarball"
    rm -rf "$rootfs" "$rootfs.log"
    log "debootstrap took $((SECONDS - start)) s"
  fi
  $DOCKER import "$tarball" debian:bookworm >/dev/null
fi

secret=()
if [ -n "$CA" ]; then secret=(--secret "id=ca,src=$(cd "$(dirname "$CA")" && pwd)/$(basename "$CA")"); fi
start=$SECONDS
if [ -n "$PREBUILT" ]; then
  context="$PREBUILT/image-context"
  rm -rf "$context" && mkdir -p "$context"
  "$ROOT/docker/stage.sh" "$ROOT" "$PREBUILT" "$context/stage"
  "${build[@]}" -q -f "$ROOT/docker/Dockerfile" --build-arg BINARIES=prebuilt --target runtime -t "$TAG" \
    "${secret[@]}" "$context" >/dev/null
  rm -rf "$context"
else
  "${build[@]}" -f "$ROOT/docker/Dockerfile" --target runtime -t "$TAG" "${secret[@]}" "$ROOT"
fi
log "built $TAG in $((SECONDS - start)) s"
