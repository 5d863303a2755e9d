# The simulated vehicle (replaces the paper's Gazebo + RotorS): the AscTec Firefly hexacopter.
# All keys: edgefly-state-publisher --print-keys
namespace: uav1
urdf: ../urdf/firefly.urdf          # relative to this file
odometry_rate_hz: 100               # the paper's 100 Hz loop
max_catch_up_s: 1.0                 # a stalled host does not freeze the physics (0: it does)
metrics:
  port: 9101
sim:
  rate_hz: 1000                     # RK4 + onboard attitude controller
  initial_p_W: [0.0, 0.0, 0.0]      # on the ground; the reference ramps in from here
