# expect: at '/serviceMonitor/interval': '10 seconds' does not match pattern
serviceMonitor:
  enabled: true
  interval: 10 seconds
