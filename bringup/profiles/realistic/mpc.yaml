# Realistic profile, MPC: bringup/uav1/mpc.yaml (loaded first) with a longer compensable delay.
delay:
  # scripts/bench-tolerance flies one-way delays up to 160 ms (round trips of ~330 ms and more with
  # jitter): the default 0.3 s would clamp the prediction there. Beyond it, still clamped.
  max_s: 0.5
