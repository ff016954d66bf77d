# The default deployment in a container on one machine: the same scripts/serve.sh and docker/nginx.conf as
# scripts/run.sh (nginx in front of one roadmap-server on a loopback port inside the container).
#   scripts/image.sh && docker-compose -f docker/compose.yaml up --no-build    (Debian's; or docker compose)
# (the Dockerfile needs BuildKit, which scripts/image.sh finds; a compose with BuildKit may build it itself).
# The one-shot `roadmap` service builds the default roadmap into the volume if it has none (BUILD_FLAGS: extra
# roadmap-build flags). Many machines: docker/stack.yaml; Kubernetes: deploy/k8s/ (docs/deployment.md).
services:
  roadmap:
    image: ${IMAGE:-continuum-roadmap:latest}
    build: {context: .., dockerfile: docker/Dockerfile}
    entrypoint: ["sh", "-c", "exec roadmap-build --out /data --if-missing $$BUILD_FLAGS"]
    environment: {BUILD_FLAGS: "${BUILD_FLAGS:-}"}
    volumes: ["roadmap-data:/data"]

  server:
    image: ${IMAGE:-continuum-roadmap:latest}
    build: {context: .., dockerfile: docker/Dockerfile}
    environment: {MAX_QUEUE: "128"}  # MAX_IN_FLIGHT: one per core by default
    ports: ["8080:8080"]
    volumes: ["roadmap-data:/data:ro"]
    depends_on: {roadmap: {condition: service_completed_successfully}}
    healthcheck:
      test: ["CMD", "/opt/roadmap/docker/healthcheck.sh"]
      interval: 5s
      retries: 12
    stop_signal: SIGTERM
    stop_grace_period: 130s  # nginx finishes its requests (queue wait + deadline), then the server drains
    restart: unless-stopped

volumes:
  roadmap-data: {}
