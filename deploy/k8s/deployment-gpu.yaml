# The GPU variant of deployment.yaml: one smoke-server on a node with an NVIDIA GPU, the GPU
# backend as the default (--backend=gpu), behind its own Service (smoke-server-gpu). Everything
# else (flags, secrets, probes, hardening) is as in deployment.yaml, whose comments explain it.
# The server certificate must also name smoke-server-gpu.smoke.svc.
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: smoke-server-gpu
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/component: gpu
    app.kubernetes.io/part-of: smoke
spec:
  replicas: 1
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: smoke-server
      app.kubernetes.io/component: gpu
  strategy:
    # The new server is ready before the old one stops; rooms on the old one end with it.
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: smoke-server
        app.kubernetes.io/component: gpu
        app.kubernetes.io/part-of: smoke
      annotations:
        # Live rooms are in memory: the cluster autoscaler must not move this pod.
        cluster-autoscaler.kubernetes.io/safe-to-evict: "false"
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      automountServiceAccountToken: false
      # Nodes with an NVIDIA GPU (label from NVIDIA GPU feature discovery / the GPU operator);
      # GPU nodes are usually tainted so that only GPU pods land there.
      nodeSelector:
        nvidia.com/gpu.present: "true"
      tolerations:
        - key: nvidia.com/gpu
          operator: Exists
          effect: NoSchedule
      enableServiceLinks: false
      # --shutdown_grace_s (10 in the ConfigMap) plus margin for the last writes.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: smoke-server
          image: smoke-server:0.1.0
          imagePullPolicy: IfNotPresent
          args:
            - --flagfile=/etc/smoke/config/smoke-server.flags
            # Later flags win over the file's: rooms without settings.backend run on the GPU.
            - --backend=gpu
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
          env:
            # What smoke-health dials and checks: the name in the server certificate.
            - name: SMOKE_HEALTH_SERVER
              value: 127.0.0.1:50051
            - name: SMOKE_HEALTH_TLS_CA_FILE
              value: /etc/smoke/tls/ca.crt
            - name: SMOKE_HEALTH_TLS_SERVER_NAME
              value: smoke-server-gpu.smoke.svc
            # The NVIDIA container toolkit mounts the EGL vendor library only for "graphics".
            - name: NVIDIA_DRIVER_CAPABILITIES
              value: compute,utility,graphics
            # Mesa keeps its shader cache here (the root filesystem is read-only).
            - name: XDG_CACHE_HOME
              value: /tmp/cache
          startupProbe:
            exec:
              command: ["/usr/local/bin/smoke-health", "check", "--timeout_s", "2"]
            periodSeconds: 2
            timeoutSeconds: 3
            failureThreshold: 30
          readinessProbe:
            exec:
              command: ["/usr/local/bin/smoke-health", "check", "--timeout_s", "2"]
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 1
          livenessProbe:
            exec:
              command: ["/usr/local/bin/smoke-health", "check", "--timeout_s", "3"]
            periodSeconds: 15
            timeoutSeconds: 5
            failureThreshold: 4
          resources:
            # Every GPU room runs its GPU calls on one server thread; the CPU does the
            # scheduling, encoding and streaming (docs/deploy.md).
            requests:
              cpu: "2"
              memory: 4Gi
              nvidia.com/gpu: 1
            limits:
              cpu: "4"
              memory: 8Gi
              nvidia.com/gpu: 1
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: config
              mountPath: /etc/smoke/config
              readOnly: true
            - name: tls
              mountPath: /etc/smoke/tls
              readOnly: true
            - name: tokens
              mountPath: /etc/smoke/tokens
              readOnly: true
            - name: state
              mountPath: /var/lib/smoke
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: config
          configMap:
            name: smoke-server-flags
        - name: tls
          secret:
            secretName: smoke-server-tls
            defaultMode: 0440
        - name: tokens
          secret:
            secretName: smoke-server-tokens
            defaultMode: 0440
        # The server's state directory (room snapshots, once the server writes them).
        - name: state
          emptyDir: {}
        - name: tmp
          emptyDir:
            sizeLimit: 256Mi
