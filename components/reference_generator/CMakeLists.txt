# reference_generator: the trajectory the MPC tracks (a circle and a helix as the paper flies, and more), published
# as a preview on the robot clock. The core holds the math; the node (DDS I/O) is added beside it.
add_subdirectory(core)
add_subdirectory(node)
