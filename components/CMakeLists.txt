# Every component is a core library (math, Eigen/std only), a node (DDS I/O) and a small main.
add_subdirectory(common)
foreach(component IN ITEMS state_publisher reference_generator command_relay mpc recorder link_emulator launch tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
