# The edge side of a fleet: N vehicles' NMPCs (the paper's N = 100 horizon at 100 Hz) in one process.
# All keys: edgefly-mpc-fleet --print-keys. The controller keys are edgefly-mpc's (bringup/uav1/mpc.yaml).
# Loaded on top of bringup/uav1/mpc.yaml (scripts/fleet-launch, fleet_bench.py, compose): the model of
# the shipped vehicle (its identified values, docs/identify.md) comes from there, not from here.
fleet:
  vehicles: 4                       # --vehicles N; namespaces <prefix>1 .. <prefix>N
  first_vehicle: 1                  # a shard of a larger fleet starts elsewhere (e.g. 9)
  namespace_prefix: uav
workers: 2                          # 2 cores: a pool of 2 solver threads, earliest deadline first (0 = one per vehicle)
sched:
  worker_cpus: ""                   # e.g. "0,1": worker k on CPU k mod 2
  policy: other                     # fifo/rr need CAP_SYS_NICE
controller_id: mpc-a
rate_hz: 100
horizon_steps: 100
dt_s: 0.01
solver: riccati
delay:
  compensation: true
metrics:
  port: 0                           # one endpoint for the whole fleet (labels vehicle="uavK"); 0 = off
