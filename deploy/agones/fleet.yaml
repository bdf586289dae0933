# Agones: one smoke-server per training session. The session allocator (the game's backend)
# asks for a server with a GameServerAllocation (allocation.yaml), gets back the node address
# and port, and hands them to the instructor and the trainees of that session: every room of
# the session lives on that server. When the session ends the allocator deletes the GameServer,
# and the fleet starts a fresh Ready one in its place (docs/deploy.md, "Agones").
#
# Health: smoke-server has no Agones SDK of its own. The smoke-health sidecar (same image)
# checks the server's grpc.health.v1 over TLS on loopback every 5 s, calls the SDK's Ready at
# the first SERVING answer and Health after each one; when the server stops serving the pings
# stop and Agones marks the GameServer Unhealthy after health.failureThreshold periods.
#
# TLS: clients dial NODE_ADDRESS:PORT, which no certificate can name in advance; the server
# certificate names smoke-session, and clients pass --tls_server_name=smoke-session.
# The tokens Secret and the flags ConfigMap are those of deploy/k8s/ (same namespace); the TLS
# Secret smoke-session-tls is secret.yaml here. Allocations: allocation.yaml.
---
apiVersion: agones.dev/v1
kind: Fleet
metadata:
  name: smoke-session
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-session
    app.kubernetes.io/part-of: smoke
spec:
  # Warm servers waiting for a session; a FleetAutoscaler (below) keeps a buffer of them.
  replicas: 2
  scheduling: Packed
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 25%
      maxUnavailable: 25%
  template:
    metadata:
      labels:
        app.kubernetes.io/name: smoke-session
        app.kubernetes.io/part-of: smoke
    spec:
      container: smoke-server
      ports:
        - name: grpc
          container: smoke-server
          containerPort: 50051
          portPolicy: Dynamic
          protocol: TCP
      health:
        disabled: false
        initialDelaySeconds: 10
        periodSeconds: 5
        failureThreshold: 3
      sdkServer:
        logLevel: Info
      template:
        metadata:
          labels:
            app.kubernetes.io/name: smoke-session
            app.kubernetes.io/part-of: smoke
          annotations:
            prometheus.io/scrape: "true"
            prometheus.io/port: "9464"
            prometheus.io/path: /metrics
        spec:
          automountServiceAccountToken: false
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
                # Later flags win over the file's: a session needs a few rooms, not sixteen.
                - --max_rooms=4
                - --max_subscribers=200
              ports:
                - name: metrics
                  containerPort: 9464
                  protocol: TCP
              env:
                - name: XDG_CACHE_HOME
                  value: /tmp/cache
              resources:
                requests:
                  cpu: "1"
                  memory: 1Gi
                limits:
                  cpu: "2"
                  memory: 3Gi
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
            - name: smoke-health
              image: smoke-server:0.1.0
              imagePullPolicy: IfNotPresent
              # Agones sets AGONES_SDK_HTTP_PORT in every container of the pod.
              command: ["/usr/local/bin/smoke-health", "agones", "--period_s", "5"]
              env:
                - name: SMOKE_HEALTH_SERVER
                  value: 127.0.0.1:50051
                - name: SMOKE_HEALTH_TLS_CA_FILE
                  value: /etc/smoke/tls/ca.crt
                - name: SMOKE_HEALTH_TLS_SERVER_NAME
                  value: smoke-session
              resources:
                requests:
                  cpu: 10m
                  memory: 32Mi
                limits:
                  cpu: 100m
                  memory: 64Mi
              securityContext:
                allowPrivilegeEscalation: false
                readOnlyRootFilesystem: true
                capabilities:
                  drop: ["ALL"]
              volumeMounts:
                - name: tls
                  mountPath: /etc/smoke/tls
                  readOnly: true
          volumes:
            - name: config
              configMap:
                name: smoke-server-flags
            - name: tls
              secret:
                secretName: smoke-session-tls
                defaultMode: 0440
            - name: tokens
              secret:
                secretName: smoke-server-tokens
                defaultMode: 0440
            - name: state
              emptyDir: {}
            - name: tmp
              emptyDir:
                sizeLimit: 256Mi
---
# Keeps two Ready (unallocated) servers so a new session starts without waiting for a pod.
apiVersion: autoscaling.agones.dev/v1
kind: FleetAutoscaler
metadata:
  name: smoke-session
  namespace: smoke
spec:
  fleetName: smoke-session
  policy:
    type: Buffer
    buffer:
      bufferSize: 2
      minReplicas: 2
      maxReplicas: 50
