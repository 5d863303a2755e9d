# Scenario "hot-standby": two MPC replicas per vehicle (mpc-a strength 300, mpc-b 150) kept on
# different workers, with a PriorityClass; two vehicles.
mpc:
  replicas: 2
  ownershipStrengths: [300, 150]
  standbyAntiAffinity: required
priorityClass:
  create: true
vehicles:
  uav1:
    metricsPort: 9103
  uav2:
    metricsPort: 9113
