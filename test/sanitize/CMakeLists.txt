# Sanitizer runs (scripts/run-sanitizers, docs/sanitizers.md).
# In the normal build: the ctest entries that make CI run them (labels system and sanitize; each one
# configures and builds its own clang tree, so they sit with the other expensive system tests).
# In the sanitizer tree itself (EDGEFLY_SANITIZER_BUILD=address, build-san/): the target that builds
# only what the unit and integration labels need.
set(EDGEFLY_SANITIZER_BUILD "" CACHE STRING "set by scripts/run-sanitizers in its own trees: address or thread")

if(EDGEFLY_SANITIZER_BUILD STREQUAL "")
  foreach(kind IN ITEMS asan tsan)
    add_test(NAME system.sanitize.${kind} COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/run-sanitizers --${kind})
    # A cold clang build (build-san/ or build-tsan/) on a 2-core machine, then the runs.
    set_tests_properties(system.sanitize.${kind} PROPERTIES LABELS "system;sanitize" TIMEOUT 2400 RUN_SERIAL TRUE
      SKIP_RETURN_CODE 77)
  endforeach()
  return()
endif()

# Every executable of the tree except those only the system tests, benchmarks and fuzzing use: the
# unit and integration tests and every program they start (a new unit test or integration tool is
# picked up without a change here; one for the system tests only costs compile time until listed).
# (A global property: the collection runs deferred, in the top-level directory's scope.)
set_property(GLOBAL PROPERTY EDGEFLY_SANITIZE_SKIP
  edgefly-link-emulator edgefly-mpc-fleet edgefly-fleet-sim     # system tests (netns, fleet, resilience)
  edgefly-rogue edgefly-sec-rogue                               # system tests (resilience, security)
  edgefly-udp-pingpong edgefly-dds-pingpong edgefly-mpc-bench)  # benchmarks
function(edgefly_collect_executables dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  get_property(skip GLOBAL PROPERTY EDGEFLY_SANITIZE_SKIP)
  set(found "")
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "EXECUTABLE" AND NOT t IN_LIST skip AND NOT t MATCHES "^edgefly_fuzz_")
      list(APPEND found ${t})
    endif()
  endforeach()
  foreach(d IN LISTS subdirs)
    edgefly_collect_executables(${d} sub)
    list(APPEND found ${sub})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()
function(edgefly_add_sanitize_target)
  edgefly_collect_executables(${PROJECT_SOURCE_DIR} executables)
  add_custom_target(edgefly_sanitize_asan)
  add_dependencies(edgefly_sanitize_asan ${executables})
endfunction()
# Deferred to the end of the top-level CMakeLists.txt, when every component's targets exist.
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL edgefly_add_sanitize_target)
