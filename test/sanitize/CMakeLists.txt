# Sanitizer runs (scripts/run-sanitizers, docs/sanitizers.md).
# In the normal build: nothing yet (see below).
# In the sanitizer tree itself (EDGEFLY_SANITIZER_BUILD=address, build-san/): the target that builds
# only what the unit and integration labels need.
set(EDGEFLY_SANITIZER_BUILD "" CACHE STRING "set by scripts/run-sanitizers in its own trees: address or thread")

if(EDGEFLY_SANITIZER_BUILD STREQUAL "")
  # No ctest entry yet for `scripts/run-sanitizers --asan` or `--tsan`: neither was verified after the
  # last merge of main (docs/sanitizers.md says what is missing). The fuzz run is test/fuzz's system.fuzz.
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
