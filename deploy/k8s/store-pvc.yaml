# The store: one volume every node mounts, read-only for the servers (ReadOnlyMany), writable for the build jobs
# (a second claim on the same export). Each claim binds one of the PersistentVolumes of store-pv-nfs.yaml.
# Size: two roadmap versions (--keep 2) of the full default roadmap, 1.3 GB each, and room.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: roadmap-store
spec:
  accessModes: [ReadOnlyMany]
  storageClassName: ""
  volumeName: roadmap-store
  resources:
    requests: {storage: 4Gi}
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: roadmap-store-writer
spec:
  accessModes: [ReadWriteMany]
  storageClassName: ""
  volumeName: roadmap-store-writer
  resources:
    requests: {storage: 4Gi}
