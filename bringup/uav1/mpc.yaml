# The edge MPC: the paper's NMPC, 100 Hz, horizon N = 100, dt = 10 ms.
# All keys: edgefly-mpc --print-keys
namespace: uav1
controller_id: mpc-a
rate_hz: 100
horizon_steps: 100
dt_s: 0.01
solver: riccati                     # riccati | ceres
delay:
  compensation: true                # predict the state over the measured round trip
metrics:
  port: 9103
