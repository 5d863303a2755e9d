# Every component is a core library (math, Eigen/std only), a node (DDS I/O) and a small main.
set(EDGEFLY_COMPONENTS "state_publisher;reference_generator;command_relay;mpc;recorder;link_emulator;launch;tools;fleet;foxglove_bridge"
    CACHE STRING "Components to build (all by default)")
# edgefly_library(<name> INCLUDE <dir> SOURCES <files> [PUBLIC <libs>] [PRIVATE <libs>]): the static
# library edgefly_<name> (alias edgefly::<name>) with its headers under <dir>, warnings on, installed.
function(edgefly_library name)
  cmake_parse_arguments(ARG "" "INCLUDE" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(edgefly_${name} STATIC ${ARG_SOURCES})
  add_library(edgefly::${name} ALIAS edgefly_${name})
  target_include_directories(edgefly_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${ARG_INCLUDE}>)
  target_link_libraries(edgefly_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE} edgefly_warnings)
  install(TARGETS edgefly_${name} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

add_subdirectory(common)
foreach(component IN LISTS EDGEFLY_COMPONENTS)
  add_subdirectory(${component})
endforeach()
