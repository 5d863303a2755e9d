# Scenario "default": the chart's own values (host networking, security on with the
# default Secret name, one vehicle, one MPC). Nothing to override.
{}
