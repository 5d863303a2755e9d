# expect: at '/mpc/baseConfig': .*does not match pattern
# The MPC's base config is a file in the image: an absolute path to a YAML file, or "" for none.
mpc:
  baseConfig: uav1/mpc.yaml
