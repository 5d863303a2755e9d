# expect: port 9103 is used by both discovery.servers\[0\].port
# A discovery port that equals an MPC metrics port.
discovery:
  servers:
    - port: 9103
    - port: 11812
