# The image: one runtime stage, fed by either of two stages (docs/deployment.md, scripts/image.sh).
#   BINARIES=build     (default) compiles from the sources in a build stage: scripts/install-deps.sh --build-only,
#                      then the executables only. Context: the repository (.dockerignore).
#   BINARIES=prebuilt  takes an already built tree laid out by docker/stage.sh (the host is Debian 12 too).
#                      Context: the directory scripts/image.sh --prebuilt prepares.
# The optional secret `ca` (a CA bundle, e.g. an inspecting proxy's) reaches npm only, never a layer:
#   --secret id=ca,src=/etc/ssl/certs/ca-certificates.crt
ARG BINARIES=build

FROM debian:bookworm AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/
COPY web/package.json web/package-lock.json web/
RUN --mount=type=secret,id=ca \
    if [ -s /run/secrets/ca ]; then export NODE_EXTRA_CA_CERTS=/run/secrets/ca; fi \
 && scripts/install-deps.sh --build-only && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DROADMAP_WITH_OMPL=ON >/dev/null \
 && cmake --build build -j"$(nproc)" --target roadmap-build roadmap-server roadmap-query roadmap-bench \
 && docker/stage.sh /src /src/build /stage

FROM scratch AS prebuilt
COPY stage/ /stage/

FROM ${BINARIES} AS binaries

FROM debian:bookworm AS runtime
# Shared libraries of the four executables only: no compiler, no npm.
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libsqlite3-0 libcpp-httplib0.11 libnlopt0 libompl16 nginx-light ca-certificates >/dev/null \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /nonexistent --shell /usr/sbin/nologin roadmap \
 && mkdir /data && chown roadmap /data
COPY --from=binaries /stage/opt/roadmap/ /opt/roadmap/
RUN ln -s /opt/roadmap/build/builder/roadmap-build /opt/roadmap/build/server/roadmap-query /usr/local/bin/

USER roadmap
ENV BUILD=/opt/roadmap/build DATA=/data HOST=0.0.0.0 PORT=8080
EXPOSE 8080
# The store is mounted at /data, read-only for the server (a build job mounts it writable). Health checks are
# the orchestrator's (docker/healthcheck.sh in compose and the stack, httpGet in deploy/k8s/): jobs have none.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/opt/roadmap/scripts/serve.sh"]
