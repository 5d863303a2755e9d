# command_relay: the robot-side relay between the edge MPC and the vehicle, with its failsafe.
# The core holds validation, plan playback, the state machine and the timing chain; the node
# (DDS I/O) is added beside it.
add_subdirectory(core)
add_subdirectory(node)
