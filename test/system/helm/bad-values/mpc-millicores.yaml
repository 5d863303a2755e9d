# expect: at '/mpc/resources/cpu': got string, want integer
# Millicores for the MPC are rejected too.
mpc:
  resources:
    cpu: 500m
    memory: 512Mi
