# Scenario "discovery-server": DDS Security with secure Fast DDS discovery servers
# (security.discovery=server) instead of the default simple discovery. Renders and lints, but with
# Fast DDS 2.9.1 the servers and clients abort as soon as a client connects (docs/security.md,
# "Discovery"): kept so the server path stays checked for a Fast DDS with that fix.
security:
  discovery: server
