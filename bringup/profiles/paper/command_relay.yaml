# The paper's profile: bringup/uav1/command_relay.yaml as it is, nothing overridden (see ../README.md).
