# Every component is a core library (math, Eigen/std only), a node (DDS I/O) and a small main.
set(EDGEFLY_COMPONENTS "state_publisher;reference_generator;command_relay;mpc;recorder;link_emulator;launch;tools;fleet;foxglove_bridge"
    CACHE STRING "Components to build (all by default)")
add_subdirectory(common)
foreach(component IN LISTS EDGEFLY_COMPONENTS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
