# expect: at '/mpc/probes/liveness/periodSeconds': minimum: got 0, want 1
# A zero probe period is invalid.
mpc:
  probes:
    liveness:
      periodSeconds: 0
      failureThreshold: 3
