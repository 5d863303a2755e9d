# Realistic profile, link: WiFi beyond a mean, on top of bringup/uav1/link_emulator.yaml (the paper's
# mean delays, loaded first). The model and the sources of its values: docs/results.md ("The
# realistic profile"). Samples per direction: up ~220/s (odometry 100, loop timing 100, reference
# 20), down ~110/s (commands 100, diagnostics 10): burst lengths below are in those samples.
uplink:
  delay_ms: 14.2                  # the paper's measured mean (Docker over WiFi)
  jitter_ms: 3.0                  # lognormal, as the base
  distribution: lognormal
  tail_pct: 1.0                   # 1 % of samples held an extra Pareto spike (802.11 retries, contention) ...
  tail_scale_ms: 5.0              # ... of at least 5 ms ...
  tail_shape: 1.5                 # ... with P(S > x) = (5 ms / x)^1.5: 3 % of spikes exceed 50 ms ...
  tail_max_ms: 150.0              # ... truncated at 150 ms
  burst_enter_pct: 0.2            # Gilbert-Elliott: 1 % of samples lost (0.2 / (0.2 + 20)) ...
  burst_exit_pct: 20.0            # ... in bursts of 5 samples on average (~23 ms up, ~45 ms down)
downlink:
  delay_ms: 17.6
  jitter_ms: 3.0
  distribution: lognormal
  tail_pct: 1.0
  tail_scale_ms: 5.0
  tail_shape: 1.5
  tail_max_ms: 150.0
  burst_enter_pct: 0.2
  burst_exit_pct: 20.0
outages:
  per_min: 2.0                    # short outages of both directions (roaming, a scan, interference) ...
  min_s: 0.05                     # ... 50 to 300 ms each, uniform: 0.6 % of the time down
  max_s: 0.3
seed: 1                           # scripts/bench-tolerance sets it per seed
