# smoke-server's flags, one per line, read with --flagfile (Abseil flags). The TLS and token
# flags point into the Secret mounts of deployment.yaml. `smoke-server --help` lists every flag;
# tests/deploy/check_deploy.py checks that each one here exists.
---
apiVersion: v1
kind: ConfigMap
metadata:
  name: smoke-server-flags
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/part-of: smoke
data:
  smoke-server.flags: |
    --listen=0.0.0.0:50051
    --metrics_address=0.0.0.0
    --metrics_port=9464
    --tls_cert_file=/etc/smoke/tls/tls.crt
    --tls_key_file=/etc/smoke/tls/tls.key
    --token_file=/etc/smoke/tokens/tokens.txt
    --backend=auto
    --threads=2
    --solver_threads=1
    --max_rooms=16
    --max_subscribers=1000
    --shutdown_grace_s=10
