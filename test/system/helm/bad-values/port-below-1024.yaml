# expect: minimum: got 80, want 1,?024
# Non-root containers cannot bind ports below 1024.
vehicles:
  uav1:
    metricsPort: 80
