# Scenario "generic-model": no base config from the image; the MPC starts from its built-in generic
# model (drag 0.01 1/s, unit gains) plus mpc.config, as for an airframe without an identified model.
mpc:
  baseConfig: ""
