# The address clients dial: smoke-server.smoke.svc:50051 (TLS). One room lives on one server,
# so this Service fronts a single-replica Deployment; scale out with more Deployments or with the
# Agones fleet (docs/deploy.md, "Scaling out"). Port 9464 is for Prometheus only. The second
# Service fronts the GPU variant (deployment-gpu.yaml).
---
apiVersion: v1
kind: Service
metadata:
  name: smoke-server
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/part-of: smoke
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/component: cpu
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
---
apiVersion: v1
kind: Service
metadata:
  name: smoke-server-gpu
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/part-of: smoke
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/component: gpu
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
