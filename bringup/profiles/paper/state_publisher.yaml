# The paper's profile: bringup/uav1/state_publisher.yaml as it is, nothing overridden (see ../README.md).
