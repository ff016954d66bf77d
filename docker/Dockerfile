# Multi-stage build: the build stage runs the same scripts CI runs.
FROM debian:bookworm AS build
WORKDIR /src
COPY . .
RUN scripts/install-deps.sh && scripts/build.sh

FROM debian:bookworm-slim AS runtime
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends libsqlite3-0 libcpp-httplib0.11 libnlopt0 ca-certificates \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/builder/roadmap-build /src/build/server/roadmap-server /src/build/server/roadmap-query \
     /src/build/bench/roadmap-bench /usr/local/bin/
RUN useradd --system --uid 10001 roadmap
USER roadmap
EXPOSE 8080
# The store is mounted at /data (read-only for the servers).
ENTRYPOINT ["roadmap-server", "--host", "0.0.0.0", "--port", "8080", "--data", "/data"]
