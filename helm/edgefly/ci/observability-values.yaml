# Scenario "observability": the Prometheus ServiceMonitor and the Grafana dashboard ConfigMap (both
# off by default), as for kube-prometheus-stack, over a simulated vehicle with hot standby, so that
# every kind of metrics Service (MPC replicas a and b, the simulation pod) is scraped.
simulation:
  enabled: true
mpc:
  replicas: 2
serviceMonitor:
  enabled: true
  labels:
    release: kube-prometheus-stack
grafana:
  dashboard:
    enabled: true
    annotations:
      grafana_folder: edgefly
