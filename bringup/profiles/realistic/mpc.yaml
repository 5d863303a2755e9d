# Realistic profile, MPC: bringup/uav1/mpc.yaml (loaded first) with a longer compensable delay.
delay:
  # scripts/bench-tolerance flies one-way delays up to 160 ms (round trips of ~330 ms and more with
  # jitter): the default 0.3 s would clamp the prediction there. Beyond it, still clamped.
  max_s: 0.5
solver_options:
  # Real-time iteration: one SQP iteration per sample from the shifted warm start (docs/mpc.md). Under
  # this profile's noise and gusts `sqp` needs ~2.95 iterations per sample; flown over DDS on the same
  # seeds (docs/results.md "RTI over DDS"), `rti` tracks within 2 % of it at about half the solve time.
  scheme: rti
