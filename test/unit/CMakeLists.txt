# Unit tests of the core libraries: pure math, no DDS, no processes.
add_subdirectory(support)  # edgefly_add_alloc_test(): the per-cycle allocation checks
foreach(component IN ITEMS common state_publisher reference_generator command_relay mpc recorder link_emulator tools foxglove_bridge fleet launch)
  if(component STREQUAL "common" OR component IN_LIST EDGEFLY_COMPONENTS)
    add_subdirectory(${component})
  endif()
endforeach()
