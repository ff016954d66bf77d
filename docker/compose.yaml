# The default deployment in a container: the same scripts/serve.sh and docker/nginx.conf as scripts/run.sh
# (nginx in front of one roadmap-server on a loopback port inside the container).
#   docker compose -f docker/compose.yaml up --build
# The one-shot `roadmap` service builds the default roadmap into the volume if it has none.
services:
  roadmap:
    build: {context: .., dockerfile: docker/Dockerfile}
    entrypoint: ["roadmap-build", "--out", "/data", "--if-missing"]
    volumes: ["roadmap-data:/data"]

  server:
    build: {context: .., dockerfile: docker/Dockerfile}
    environment: {MAX_QUEUE: "128"}  # MAX_IN_FLIGHT: one per core by default
    ports: ["8080:8080"]
    volumes: ["roadmap-data:/data:ro"]
    depends_on: {roadmap: {condition: service_completed_successfully}}
    healthcheck:
      test: ["CMD-SHELL", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /v1/health HTTP/1.0\\r\\n\\r\\n' >&3 && grep -q '\"ready\":true' <&3"]
      interval: 5s
      retries: 12
    stop_signal: SIGTERM
    stop_grace_period: 130s  # nginx finishes its requests (queue wait + deadline), then the server drains
    restart: unless-stopped

volumes:
  roadmap-data: {}
