# The paper's profile: bringup/uav1/reference_generator.yaml as it is, nothing overridden (see ../README.md).
