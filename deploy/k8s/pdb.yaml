# Voluntary disruptions (node drains) leave at least one replica serving.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: roadmap-server
spec:
  minAvailable: 1
  selector:
    matchLabels: {app.kubernetes.io/name: roadmap-server}
