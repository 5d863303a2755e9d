# expect: at '/mpc/resources/cpu': got number, want integer
# The MPC needs whole cores (Guaranteed QoS, static CPU manager).
mpc:
  resources:
    cpu: 1.5
    memory: 512Mi
