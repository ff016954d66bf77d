# The fleet's batch rebuild: one index per robot description of the image's /opt/roadmap/fleet (deploy/fleet/),
# each building its own description unless the store has it (docker/build-fleet.sh); a failed index never
# touches the others' roadmaps. Builders in one store take turns (a lock file), so one at a time.
apiVersion: batch/v1
kind: Job
metadata:
  name: roadmap-fleet-build
spec:
  completionMode: Indexed
  completions: 3   # the number of descriptions
  parallelism: 1
  backoffLimit: 6
  template:
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: build
          image: continuum-roadmap:latest
          imagePullPolicy: IfNotPresent
          command: ["/opt/roadmap/docker/build-fleet.sh"]
          env:
            - name: SLOT
              valueFrom:
                fieldRef: {fieldPath: "metadata.annotations['batch.kubernetes.io/job-completion-index']"}
            - {name: DATA, value: /data}
          resources:  # a build uses every core it is given; memory: the roadmap in the making
            requests: {cpu: "2", memory: 4Gi}
            limits: {memory: 6Gi}
          securityContext:
            allowPrivilegeEscalation: false
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: store, mountPath: /data}
      volumes:
        - name: store
          persistentVolumeClaim: {claimName: roadmap-store-writer}
