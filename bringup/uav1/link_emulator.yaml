# Emulated WiFi between the robot (domain 0) and the edge (domain 1): the paper's measured means.
namespace: uav1
robot_domain_id: 0
edge_domain_id: 1
uplink:   {delay_ms: 14.2, jitter_ms: 3.0, distribution: lognormal}
downlink: {delay_ms: 17.6, jitter_ms: 3.0, distribution: lognormal}
metrics:
  port: 9106
