# The paper's profile: bringup/uav1/link_emulator.yaml as it is, nothing overridden (see ../README.md).
