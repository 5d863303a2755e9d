# expect: port 9103 is used by both vehicles.uav1.metricsPort \(MPC replica a\) and vehicles.uav2.metricsPort
# Under hostNetwork two MPCs on one port cannot share a node.
vehicles:
  uav1:
    metricsPort: 9103
  uav2:
    metricsPort: 9103
