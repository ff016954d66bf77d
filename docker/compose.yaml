# Two server replicas behind nginx over one read-only roadmap volume.
#   docker compose -f docker/compose.yaml up --build
# The one-shot `roadmap` service builds the default roadmap into the volume if it has none.
services:
  roadmap:
    build: {context: .., dockerfile: docker/Dockerfile}
    entrypoint: ["roadmap-build", "--out", "/data", "--if-missing"]
    user: "10001"
    volumes: ["roadmap-data:/data"]

  replica-1: &replica
    build: {context: .., dockerfile: docker/Dockerfile}
    command: ["--threads", "2", "--max-in-flight", "8"]
    volumes: ["roadmap-data:/data:ro"]
    depends_on: {roadmap: {condition: service_completed_successfully}}
    healthcheck:
      test: ["CMD-SHELL", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /v1/health HTTP/1.0\\r\\n\\r\\n' >&3 && grep -q '\"ready\":true' <&3"]
      interval: 5s
      retries: 12
    stop_signal: SIGTERM
    stop_grace_period: 70s
    restart: unless-stopped

  replica-2: *replica

  nginx:
    image: nginx:1.22
    ports: ["8080:8080"]
    volumes: ["./nginx.conf:/etc/nginx/nginx.conf:ro"]
    depends_on:
      replica-1: {condition: service_healthy}
      replica-2: {condition: service_healthy}

volumes:
  roadmap-data: {}
