# The TLS Secret of the Agones fleet (fleet.yaml): the certificate names smoke-session, the name
# clients pass as --tls_server_name, since they dial a node address no certificate can know.
# A template: create it from files instead (docs/deploy.md, "Secrets"):
#   kubectl -n smoke create secret generic smoke-session-tls \
#     --from-file=tls.crt --from-file=tls.key --from-file=ca.crt
---
apiVersion: v1
kind: Secret
metadata:
  name: smoke-session-tls
  namespace: smoke
  labels:
    app.kubernetes.io/name: smoke-session
    app.kubernetes.io/part-of: smoke
type: kubernetes.io/tls
stringData:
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
