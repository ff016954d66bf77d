# The replicas behind one cluster address; an Ingress or LoadBalancer in front is the cluster's own.
apiVersion: v1
kind: Service
metadata:
  name: roadmap-server
  labels: {app.kubernetes.io/name: roadmap-server}
spec:
  selector: {app.kubernetes.io/name: roadmap-server}
  ports:
    - {name: http, port: 8080, targetPort: http, protocol: TCP}
