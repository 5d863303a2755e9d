# The reference trajectory. The paper flies a circle and a helix; default here: the helix.
# All keys: edgefly-reference-generator --print-keys
namespace: uav1
type: helix                         # hover | step | circle | helix | figure8 | waypoints
publish_rate_hz: 20                  # the preview (1.5 s) covers the horizon: 20 Hz costs the MPC less CPU than 100 (docs/results.md)
start_mode: odometry                # ramp in from where the vehicle is
metrics:
  port: 9102
