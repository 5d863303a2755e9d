# The paper's profile: bringup/uav1/mpc.yaml as it is, nothing overridden (see ../README.md).
