# The namespace every smoke object lives in. Apply the folder in order with
#   kubectl apply -f deploy/k8s/namespace.yaml && kubectl apply -f deploy/k8s/
---
apiVersion: v1
kind: Namespace
metadata:
  name: smoke
  labels:
    app.kubernetes.io/part-of: smoke
