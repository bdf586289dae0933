# A running server holds live training rooms in memory: no voluntary eviction (node drain,
# cluster-autoscaler scale-down) may take it while it runs. Drain a node by first moving the
# sessions (or waiting for them to end), then deleting the pod. The GPU variant gets the same.
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: smoke-server
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/part-of: smoke
spec:
  maxUnavailable: 0
  selector:
    matchLabels:
      app.kubernetes.io/name: smoke-server
