# Allocation checks of the per-cycle paths (see alloc_check.hpp): operator new counted, and Eigen's
# own heap use caught by EIGEN_RUNTIME_NO_MALLOC with an eigen_assert that NDEBUG does not remove.
# Every translation unit of such a test, the libraries under test included, must see
# eigen_no_malloc.hpp first, so edgefly_add_alloc_test() compiles their sources again into the
# test binary (their own archives are still linked for their usage requirements; the linker takes
# no member from them, every symbol being defined by the recompiled objects already).
add_library(edgefly_alloc_check STATIC alloc_check.cpp)
target_include_directories(edgefly_alloc_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(edgefly_alloc_check PUBLIC "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/eigen_no_malloc.hpp")
target_link_libraries(edgefly_alloc_check PUBLIC Eigen3::Eigen PRIVATE edgefly_warnings)

# edgefly_add_alloc_test(NAME SOURCES <test sources> RECOMPILE <targets> [LINK <more libraries>])
function(edgefly_add_alloc_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;RECOMPILE;LINK" ${ARGN})
  set(sources ${ARG_SOURCES})
  foreach(target IN LISTS ARG_RECOMPILE)
    get_target_property(target_sources ${target} SOURCES)
    get_target_property(target_dir ${target} SOURCE_DIR)
    foreach(source IN LISTS target_sources)
      if(NOT IS_ABSOLUTE "${source}")
        set(source "${target_dir}/${source}")
      endif()
      if(source MATCHES "\\.(cpp|cxx|cc)$")
        list(APPEND sources "${source}")
      endif()
    endforeach()
  endforeach()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE edgefly_alloc_check ${ARG_RECOMPILE} ${ARG_LINK} GTest::gtest_main
    edgefly_warnings)
  gtest_discover_tests(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit DISCOVERY_TIMEOUT 30)
endfunction()
