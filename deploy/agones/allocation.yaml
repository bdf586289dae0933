# What the session allocator sends for each new training session (kubectl create -f, not apply:
# every allocation is a new object). Agones answers with a Ready GameServer of the fleet, now
# Allocated, and its status.address and status.ports (the one named grpc) are where the
# session's instructor and trainees connect (with --tls_server_name=smoke-session). The label
# records the session on the GameServer so that the allocator can delete it when the session ends.
---
apiVersion: allocation.agones.dev/v1
kind: GameServerAllocation
metadata:
  generateName: smoke-session-
  namespace: smoke
spec:
  selectors:
    - matchLabels:
        agones.dev/fleet: smoke-session
  metadata:
    labels:
      session-id: REPLACE-WITH-THE-SESSION-ID
