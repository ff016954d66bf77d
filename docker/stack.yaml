# The Docker Swarm stack (docs/spec.md 12.5, docs/deployment.md): server replicas over one read-only store,
# an nginx edge per node, the roadmap build and the fleet's batch build as jobs.
#   scripts/image.sh [--prebuilt build]          # the image, on every node (or in a registry: IMAGE=...)
#   docker swarm init
#   STORE=/srv/roadmap docker stack deploy --resolve-image never -c docker/stack.yaml roadmap
# Variables: IMAGE, STORE (the store's directory on every node: a bind here, NFS on a real cluster, see
# `volumes`), FLEET_STORE, REPLICAS (one per 2 cores of the nodes), REPLICA_CPUS (threads and computing slots
# of a replica), EDGE_PORT, BUILD_FLAGS (extra roadmap-build flags, e.g. a small discretization), FLEET_SIZE
# (the number of descriptions in /opt/roadmap/fleet or FLEET_DIR).
# The jobs (mode: replicated-job) need a docker client newer than Debian 12's docker.io (20.10); 28.2 was used.
# A new roadmap version reaches every replica by a rolling restart, start-first and health-gated:
#   docker service update --force roadmap_server
services:
  server:
    image: ${IMAGE:-continuum-roadmap:latest}
    environment:
      THREADS: "${REPLICA_CPUS:-2}"
      MAX_IN_FLIGHT: "${REPLICA_CPUS:-2}"  # one computing query per core of the replica
      MAX_QUEUE: "128"
      # Behind the edge every request comes from its address: the per-client counts are the edge's to keep.
      SCENE_UPLOADS_PER_CLIENT: "32"
      LARGE_BODIES_PER_CLIENT: "64"
    volumes:
      - {type: volume, source: store, target: /data, read_only: true}
    networks: [roadmap]
    # Ready = /v1/health answers "ready": true (200 only once the roadmap is loaded and verified). Swarm puts a
    # task into tasks.server only once it is healthy, and replaces one that stops being healthy.
    healthcheck:
      test: ["CMD", "/opt/roadmap/docker/healthcheck.sh"]
      interval: 2s
      timeout: 3s
      retries: 3
      start_period: 120s  # loading the full store verifies 1.3 GB of checksums
    # SIGTERM to scripts/serve.sh: its nginx stops accepting and finishes every request it holds (at most the
    # queue timeout + the largest deadline, 60 + 60 s, its read timeout 130 s), then roadmap-server drains.
    stop_signal: SIGTERM
    stop_grace_period: 130s
    deploy:
      mode: replicated
      replicas: ${REPLICAS:-2}
      endpoint_mode: dnsrr  # no virtual IP: the edge resolves tasks.server (the routing mesh needs IPVS)
      resources:
        limits: {cpus: "${REPLICA_CPUS:-2}", memory: 2G}
        reservations: {memory: 512M}
      restart_policy: {condition: any, delay: 2s}
      update_config:
        parallelism: 1
        delay: 0s
        order: start-first      # the new task is healthy (its roadmap loaded) before the old one drains
        failure_action: rollback
        monitor: 10s
        max_failure_ratio: 0
      rollback_config: {parallelism: 1, order: start-first}

  edge:
    image: ${IMAGE:-continuum-roadmap:latest}
    entrypoint: ["/usr/sbin/nginx", "-c", "/opt/roadmap/docker/edge.conf", "-e", "stderr", "-g", "daemon off;"]
    ports:
      - {target: 8080, published: "${EDGE_PORT:-8080}", protocol: tcp, mode: host}
    networks: [roadmap]
    healthcheck:  # nginx itself; the replicas have their own
      test: ["CMD", "bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080"]
      interval: 5s
      timeout: 2s
      retries: 3
    stop_signal: SIGQUIT  # nginx: stop accepting, finish what it holds
    stop_grace_period: 130s
    deploy:
      mode: global  # one per node, on the node's own port
      update_config: {order: stop-first, failure_action: rollback}
      restart_policy: {condition: any, delay: 1s}

  # The default roadmap, built into the store unless it has one (--if-missing). Servers started before it has
  # finished restart until a complete roadmap exists. Run it again: docker service update --force roadmap_build
  build:
    image: ${IMAGE:-continuum-roadmap:latest}
    entrypoint: ["sh", "-c", "exec roadmap-build --out /data --if-missing $$BUILD_FLAGS"]
    environment: {BUILD_FLAGS: "${BUILD_FLAGS:-}"}
    volumes:
      - {type: volume, source: store, target: /data}
    networks: [roadmap]
    deploy:
      mode: replicated-job
      replicas: 1
      restart_policy: {condition: on-failure, max_attempts: 2}

  # The fleet's batch rebuild: one task per robot description, each picking its own by its slot
  # (docker/build-fleet.sh); a failed task never touches the others' roadmaps. Each description is a named robot
  # of the store FLEET_STORE (docs/spec.md 12.3); set FLEET_STORE to STORE for the servers to answer them too.
  fleet:
    image: ${IMAGE:-continuum-roadmap:latest}
    entrypoint: ["/opt/roadmap/docker/build-fleet.sh"]
    environment:
      SLOT: "{{.Task.Slot}}"
      BUILD_FLAGS: "${BUILD_FLAGS:-}"
      FLEET_DIR: /opt/roadmap/fleet
    volumes:
      - {type: volume, source: fleet-store, target: /data}
    networks: [roadmap]
    deploy:
      mode: replicated-job
      replicas: ${FLEET_SIZE:-3}
      restart_policy: {condition: on-failure, max_attempts: 2}

networks:
  roadmap:
    driver: overlay
    attachable: true

# Here: the store's directory on the node, bound. On a real cluster every node mounts the same export, e.g.
#   driver_opts: {type: nfs, o: "addr=nfs.example,nfsvers=4.1,ro", device: ":/export/roadmap"}
# (read-only for the servers; the build jobs run where it is writable).
volumes:
  store:
    driver: local
    driver_opts: {type: none, o: bind, device: "${STORE:-/srv/roadmap}"}
  fleet-store:
    driver: local
    driver_opts: {type: none, o: bind, device: "${FLEET_STORE:-/srv/roadmap-fleet}"}
