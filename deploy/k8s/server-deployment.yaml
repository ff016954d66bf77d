# Server replicas over one read-only store (docs/spec.md 12.5, docs/deployment.md). Each pod runs the image's
# scripts/serve.sh: nginx on :8080 in front of one roadmap-server. One replica per 2 cores: THREADS and
# MAX_IN_FLIGHT equal the CPU request. A new roadmap version: build it into the store (fleet-build-job.yaml or a
# roadmap-build run), then `kubectl rollout restart deployment/roadmap-server` (maxUnavailable 0: every new pod
# is ready, its roadmap loaded, before an old one drains).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: roadmap-server
  labels: {app.kubernetes.io/name: roadmap-server}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: roadmap-server}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 0, maxSurge: 1}
  template:
    metadata:
      labels: {app.kubernetes.io/name: roadmap-server}
    spec:
      # SIGTERM (Kubernetes' only stop signal here) after preStop: serve.sh's nginx stops accepting and finishes
      # what it holds, at most the queue timeout + the largest deadline (60 + 60 s; nginx's read timeout 130 s),
      # then roadmap-server drains. 130 s + the 5 s of preStop.
      terminationGracePeriodSeconds: 135
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: server
          image: continuum-roadmap:latest
          imagePullPolicy: IfNotPresent
          env:
            - {name: HOST, value: "0.0.0.0"}
            - {name: PORT, value: "8080"}
            - {name: THREADS, value: "2"}
            - {name: MAX_IN_FLIGHT, value: "2"}
            - {name: MAX_QUEUE, value: "128"}
            - {name: RUN_DIR, value: /tmp/serve}
          ports:
            - {name: http, containerPort: 8080, protocol: TCP}
          # /v1/health: 200 with "ready": true once the roadmap is loaded and verified, 503 while it loads.
          startupProbe:  # the full store's checksum pass reads 1.3 GB: up to 2 minutes before liveness applies
            httpGet: {path: /v1/health, port: http}
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            httpGet: {path: /v1/health, port: http}
            periodSeconds: 2
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:  # health never waits behind plans (docs/spec.md 11.1), so a slow answer means a stuck pod
            httpGet: {path: /v1/health, port: http}
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          lifecycle:
            preStop:  # endpoints drop the pod before its nginx stops accepting
              exec: {command: ["sleep", "5"]}
          # CPU: the server's threads. Memory: the replica's own (about 0.5 GiB under 32 clients) plus the store's
          # pages it maps (1.3 GB for the full default roadmap; the page cache is shared by the node's replicas
          # but charged to the pod that reads a page first).
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "2", memory: 3Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: store, mountPath: /data, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: store
          persistentVolumeClaim: {claimName: roadmap-store, readOnly: true}
        - name: tmp
          emptyDir: {sizeLimit: 64Mi}
