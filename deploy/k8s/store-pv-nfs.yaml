# An example: the same NFS export as two PersistentVolumes, one read-only (servers), one writable (build jobs).
# Replace the server and path by your own, or use a storage class that offers ReadOnlyMany.
apiVersion: v1
kind: PersistentVolume
metadata:
  name: roadmap-store
spec:
  capacity: {storage: 4Gi}
  accessModes: [ReadOnlyMany]
  persistentVolumeReclaimPolicy: Retain
  storageClassName: ""
  mountOptions: [nfsvers=4.1, ro]
  nfs: {server: nfs.example.internal, path: /export/roadmap, readOnly: true}
---
apiVersion: v1
kind: PersistentVolume
metadata:
  name: roadmap-store-writer
spec:
  capacity: {storage: 4Gi}
  accessModes: [ReadWriteMany]
  persistentVolumeReclaimPolicy: Retain
  storageClassName: ""
  mountOptions: [nfsvers=4.1]
  nfs: {server: nfs.example.internal, path: /export/roadmap}
