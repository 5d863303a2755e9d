# Scenario "multi-vehicle": three vehicles from one release, each with its own namespace and
# metrics port, and one per-vehicle override.
vehicles:
  uav1:
    metricsPort: 9103
  uav2:
    metricsPort: 9113
  uav3:
    metricsPort: 9123
    set:
      log_level: debug
