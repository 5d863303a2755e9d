# Scenario "default": the chart's own values (host networking, security on with the
# default Secret name and simple discovery - no discovery servers -, one vehicle, one MPC).
# Nothing to override.
{}
