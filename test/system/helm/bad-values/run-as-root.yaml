# expect: at '/podSecurityContext/runAsNonRoot': value must be true
# Pods run as non-root (uid 10001).
podSecurityContext:
  runAsNonRoot: false
  runAsUser: 0
