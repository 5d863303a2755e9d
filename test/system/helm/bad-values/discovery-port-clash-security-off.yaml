# expect: port 9103 is used by both discovery.servers\[0\].port
# With security off the discovery servers are always deployed, so their ports always count.
security:
  enabled: false
discovery:
  servers:
    - port: 9103
    - port: 11812
