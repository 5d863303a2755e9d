# expect: at '/discovery/servers': minItems: got 1, want 2
# A lone Fast DDS 2.9 discovery server cannot be restarted under live clients.
discovery:
  servers:
    - port: 11811
