# Scenario "simulation": the robot side simulated in the cluster (one pod per vehicle), discovery
# pinned by node addresses as for a real robot, and the helm test that checks the loop closes.
simulation:
  enabled: true
discovery:
  hostAddresses: [192.0.2.10, 192.0.2.10]
vehicles:
  uav1:
    metricsPort: 9103
  uav2:
    metricsPort: 9113
    simulationPorts:
      statePublisher: 9111
      referenceGenerator: 9112
      commandRelay: 9114
