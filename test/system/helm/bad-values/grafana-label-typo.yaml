# expect: at '/grafana/dashboard': additional properties 'labell' not allowed
grafana:
  dashboard:
    enabled: true
    labell: grafana_dashboard
