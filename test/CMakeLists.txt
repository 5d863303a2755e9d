# ctest labels: unit (core libraries, no DDS), integration (processes over real DDS on loopback),
# system (network namespaces, docker compose, helm render).
include(GoogleTest)
add_subdirectory(tools/fake_mpc)
add_subdirectory(tools/udp_pingpong)
add_subdirectory(tools/dds_pingpong)
add_subdirectory(tools/rogue)
foreach(dir IN ITEMS unit integration system fuzz sanitize)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
