# expect: port 9103 is used by both discovery.servers\[0\].port
# A discovery port that equals an MPC metrics port, where the servers are deployed (security on with
# security.discovery=server; with the default simple discovery they are not, and the same values
# are accepted: render_checks.py checks that).
security:
  discovery: server
discovery:
  servers:
    - port: 9103
    - port: 11812
