# expect: invalid propertyName 'UAV_1'
# Vehicle names become topic and Kubernetes names: lowercase DNS labels only.
vehicles:
  UAV_1:
    metricsPort: 9103
