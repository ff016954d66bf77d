# Multi-stage build: the build stage runs the same scripts CI runs.
FROM debian:bookworm AS build
WORKDIR /src
COPY . .
RUN scripts/install-deps.sh && scripts/build.sh

FROM debian:bookworm-slim AS runtime
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends libsqlite3-0 libcpp-httplib0.11 ca-certificates \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/builder/roadmap-build /src/build/server/roadmap-server /src/build/server/roadmap-query \
     /src/build/bench/roadmap-bench /usr/local/bin/
# The viewer's static files; roadmap-server finds them at ../share/continuum-roadmap/web from its binary.
COPY --from=build /src/web/*.html /src/web/*.js /src/web/*.css /usr/local/share/continuum-roadmap/web/
COPY --from=build /src/web/node_modules/three/build /usr/local/share/continuum-roadmap/web/node_modules/three/build
COPY --from=build /src/web/node_modules/three/examples/jsm /usr/local/share/continuum-roadmap/web/node_modules/three/examples/jsm
RUN useradd --system --uid 10001 roadmap
USER roadmap
EXPOSE 8080
# The store is mounted at /data (read-only for the servers).
ENTRYPOINT ["roadmap-server", "--host", "0.0.0.0", "--port", "8080", "--data", "/data"]
