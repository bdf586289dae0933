# One smoke-server on the cpu backend. One room lives on one server and clients reach it through
# the smoke-server Service, so this stays at one replica: scale out with more servers, each its
# own Deployment and Service, or with the Agones fleet (docs/deploy.md, "Scaling out").
#
# Probes: smoke-health (in the image) makes a grpc.health.v1 Check over TLS on loopback. The
# kubelet's native `grpc:` probe cannot be used yet: it speaks plaintext only, and smoke-server
# serves TLS on every non-loopback address. One check costs about 0.25 CPU s and 33 MB for
# a second (Python + grpcio), hence the 10 s and 15 s periods. A terminating pod leaves the
# Service's endpoints at once; health is NOT_SERVING from SIGTERM on as well.
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: smoke-server
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/component: cpu
    app.kubernetes.io/part-of: smoke
spec:
  replicas: 1
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: smoke-server
      app.kubernetes.io/component: cpu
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
        app.kubernetes.io/component: cpu
        app.kubernetes.io/part-of: smoke
      annotations:
        # Live rooms are in memory: the cluster autoscaler must not move this pod.
        cluster-autoscaler.kubernetes.io/safe-to-evict: "false"
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      automountServiceAccountToken: false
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
              value: smoke-server.smoke.svc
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
            # cpu backend: about 1 M particles stepped at real time per core (docs/deploy.md);
            # a room of 200k particles and 25k cells needs about 100 MB.
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              cpu: "4"
              memory: 6Gi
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
