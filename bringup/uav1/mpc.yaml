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

# The model of the shipped vehicle, the simulated AscTec Firefly (bringup/urdf/firefly.urdf), paper
# Eq. 1. The MPC's built-in model defaults are generic (drag 0.01 1/s, K = 1, tau = 0.1 s, s = 1), not
# this vehicle's. Identified from a fresh 40 s loopback helix flight flown with those generic
# defaults (2026-12-18, commit 0e5f7ae), by
#   edgefly-launch bringup/launch/loopback.launch.yaml --var TRAJECTORY=helix --var DURATION=40 \
#     --var RUN_NAME=identify-helix-solver
#   edgefly-identify runs/identify-helix-solver --base-config bringup/uav1/mpc.yaml \
#     --out runs/identify-helix-solver/mpc-identified.yaml
# (values as written there; 1-sigma 1.4e-4 for A_x, A_y, 7.7e-4 for A_z, <= 1.3e-4 for the rest;
# 10-step vx prediction RMS 4.9 -> 0.2 mm/s; docs/identify.md). The drag is what the URDF's rotor drag
# (6 rotors x 8.06e-5 x 536 rad/s at hover) plus body drag give over 1.5 kg: 0.186 1/s in x, y;
# 0.02 1/s in z (body drag only).
model:
  drag_coefficients_1ps: [0.187023, 0.187329, 0.0148434]
  roll_gain: 0.995821
  pitch_gain: 0.996767
  roll_time_constant_s: 0.0913379
  pitch_time_constant_s: 0.0934973
  thrust_scale: 1.00211
