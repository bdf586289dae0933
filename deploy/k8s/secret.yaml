# Token and TLS secrets, mounted as files (never as environment variables). These are
# templates: replace the values, or better create them from files (docs/deploy.md, "Secrets"):
#   kubectl -n smoke create secret tls smoke-server-tls --cert=tls.crt --key=tls.key
#   kubectl -n smoke create secret generic smoke-server-tokens --from-file=tokens.txt
# A cert-manager Certificate writing secretName smoke-server-tls works as well (it adds ca.crt,
# which smoke-health uses to check the server's certificate).
---
apiVersion: v1
kind: Secret
metadata:
  name: smoke-server-tokens
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/part-of: smoke
type: Opaque
stringData:
  # One per line: <token> <instructor|observer> [<name>]; tokens of at least 16 characters.
  tokens.txt: |
    REPLACE-WITH-A-RANDOM-TOKEN-1 instructor lead-instructor
    REPLACE-WITH-A-RANDOM-TOKEN-2 observer trainee-displays
---
apiVersion: v1
kind: Secret
metadata:
  name: smoke-server-tls
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-server
    app.kubernetes.io/part-of: smoke
type: kubernetes.io/tls
stringData:
  # The server's certificate must name smoke-server.smoke.svc (what clients and smoke-health
  # dial) and be signed by ca.crt.
  tls.crt: |
    -----BEGIN CERTIFICATE-----
    REPLACE-WITH-THE-SERVER-CERTIFICATE-CHAIN
    -----END CERTIFICATE-----
  tls.key: |
    -----BEGIN PRIVATE KEY-----
    REPLACE-WITH-THE-SERVER-KEY
    -----END PRIVATE KEY-----
  ca.crt: |
    -----BEGIN CERTIFICATE-----
    REPLACE-WITH-THE-CA-CERTIFICATE
    -----END CERTIFICATE-----
