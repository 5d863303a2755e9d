# Unit tests of the core libraries: pure math, no DDS, no processes.
foreach(component IN ITEMS common state_publisher reference_generator command_relay mpc tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
