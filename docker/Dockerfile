# Multi-stage build: the build stage runs the same scripts CI runs; the runtime stage runs the default
# deployment (scripts/serve.sh: Debian's nginx with docker/nginx.conf in front of roadmap-server).
FROM debian:bookworm AS build
WORKDIR /src
COPY . .
RUN scripts/install-deps.sh && scripts/build.sh

FROM debian:bookworm-slim AS runtime
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends libsqlite3-0 libcpp-httplib0.11 nginx-light libnlopt0 ca-certificates \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/builder/roadmap-build /opt/roadmap/build/builder/
COPY --from=build /src/build/server/roadmap-server /src/build/server/roadmap-query /opt/roadmap/build/server/
COPY --from=build /src/build/bench/roadmap-bench /opt/roadmap/build/bench/
COPY scripts/serve.sh /opt/roadmap/scripts/
COPY docker/nginx.conf /opt/roadmap/docker/
# The viewer's static files; roadmap-server finds them at ../share/continuum-roadmap/web from its binary,
# and is also given --web by serve.sh where that is set.
COPY --from=build /src/web/*.html /src/web/*.js /src/web/*.css /opt/roadmap/share/continuum-roadmap/web/
COPY --from=build /src/web/node_modules/three/build /opt/roadmap/share/continuum-roadmap/web/node_modules/three/build
COPY --from=build /src/web/node_modules/three/examples/jsm /opt/roadmap/share/continuum-roadmap/web/node_modules/three/examples/jsm
RUN useradd --system --uid 10001 roadmap && ln -s /opt/roadmap/build/builder/roadmap-build /usr/local/bin/ \
 && mkdir /data && chown roadmap /data

USER roadmap
ENV BUILD=/opt/roadmap/build DATA=/data HOST=0.0.0.0 PORT=8080
EXPOSE 8080
# The store is mounted at /data (read-only for the server).
ENTRYPOINT ["/opt/roadmap/scripts/serve.sh"]
