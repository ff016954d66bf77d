# The replicas behind one cluster address; an Ingress or LoadBalancer in front is the cluster's own.
apiVersion: v1
kind: Service
metadata:
  name: roadmap-server
  labels: {app.kubernetes.io/name: roadmap-server}
spec:
  selector: {app.kubernetes.io/name: roadmap-server}
  # Uploaded scenes live in one replica's memory (docs/http.md, Scenes): a client stays on one.
  sessionAffinity: ClientIP
  ports:
    - {name: http, port: 8080, targetPort: http, protocol: TCP}
