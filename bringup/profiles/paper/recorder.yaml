# The paper's profile: bringup/uav1/recorder.yaml as it is, nothing overridden (see ../README.md).
