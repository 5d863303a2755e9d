# Generates the message library from the IDL files at build time (fastddsgen 2.3; nothing generated
# is committed). ROS 2 packages get -typeros2 so their registered names are pkg::msg::dds_::Name_.
# fastddsgen is run once per package folder; it also re-emits the files a package #includes, which
# are ignored (only each package's own sources are compiled).
set(EDGEFLY_IDL_PACKAGES
  builtin_interfaces Time Duration
  std_msgs Header
  geometry_msgs Vector3 Point Quaternion Pose PoseStamped PoseWithCovariance Twist TwistWithCovariance Transform
  nav_msgs Odometry
  trajectory_msgs MultiDOFJointTrajectoryPoint MultiDOFJointTrajectory
  mav_msgs RollPitchYawrateThrust
  edgefly PlanInput MpcCommand MpcDiagnostics RelayStatus LoopTiming)
set(ros_packages builtin_interfaces std_msgs geometry_msgs nav_msgs trajectory_msgs mav_msgs)
set(all_packages ${ros_packages} edgefly)

set(gen_root ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(GLOB_RECURSE all_idl CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.idl)

set(msg_sources "")
set(pkg "")
foreach(item IN LISTS EDGEFLY_IDL_PACKAGES)
  if(item IN_LIST all_packages)
    set(pkg ${item})
    continue()
  endif()
  list(APPEND idl_of_${pkg} ${CMAKE_CURRENT_SOURCE_DIR}/${pkg}/msg/${item}.idl)
  foreach(suffix .cxx .h PubSubTypes.cxx PubSubTypes.h)
    list(APPEND out_of_${pkg} ${gen_root}/${pkg}/msg/${item}${suffix})
  endforeach()
  list(APPEND msg_sources ${gen_root}/${pkg}/msg/${item}.cxx ${gen_root}/${pkg}/msg/${item}PubSubTypes.cxx)
endforeach()

foreach(pkg IN LISTS all_packages)
  if(pkg IN_LIST ros_packages)
    set(flags -typeros2)
  else()
    set(flags "")
  endif()
  # -t: fastddsgen preprocesses every IDL file, its #includes too, into <tmp>/<Name>.idl.cc, by
  # default in /tmp/: two runs at once (packages that include the same file, in one parallel build
  # or in two builds on one machine) overwrite each other's file and generate from the wrong or an
  # empty one ("mismatched input '<EOF>'", or a header that includes another tree's Time.h).
  add_custom_command(
    OUTPUT ${out_of_${pkg}}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_root}/${pkg}/msg ${gen_root}/tmp/${pkg}
    COMMAND ${FASTDDSGEN} -cs -replace ${flags} -t ${gen_root}/tmp/${pkg} -I ${CMAKE_CURRENT_SOURCE_DIR}
            -d ${gen_root}/${pkg}/msg ${idl_of_${pkg}}
    DEPENDS ${all_idl}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "fastddsgen: ${pkg}"
    VERBATIM)
endforeach()

add_library(edgefly_msgs SHARED ${msg_sources})
add_library(edgefly::msgs ALIAS edgefly_msgs)
target_include_directories(edgefly_msgs PUBLIC $<BUILD_INTERFACE:${gen_root}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/edgefly_msgs>)
target_link_libraries(edgefly_msgs PUBLIC fastrtps fastcdr)
# Generated code is not ours to lint.
target_compile_options(edgefly_msgs PRIVATE -w)
install(TARGETS edgefly_msgs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The names that exist on the wire (relay states, command status), read from the IDL constants at
# configure time into one DDS-free header: the IDL is their one definition, for C++ (this header,
# edgefly::wire_names) and for Python (test/tools/wire_names.py parses the same lines).
set(names_root ${CMAKE_CURRENT_BINARY_DIR}/names)
function(edgefly_wire_names idl prefix names_var legend_var count_var)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${idl})
  file(STRINGS ${idl} lines REGEX "const octet ${prefix}[A-Z_]+ = [0-9]+;")
  set(names "")
  set(legend "")
  set(n 0)
  foreach(line IN LISTS lines)
    string(REGEX REPLACE ".*const octet ${prefix}([A-Z_]+) = ([0-9]+);.*" "\\1;\\2" pair "${line}")
    list(GET pair 0 name)
    list(GET pair 1 value)
    if(NOT value EQUAL n)
      message(FATAL_ERROR "${idl}: ${prefix}${name} = ${value}: number these constants 0, 1, 2, ... in order "
                          "(expected ${n}); the generated name tables are indexed by value")
    endif()
    list(APPEND names "\"${name}\"")
    string(APPEND legend " ${n} ${name}")
    math(EXPR n "${n} + 1")
  endforeach()
  if(n EQUAL 0)
    message(FATAL_ERROR "${idl}: no 'const octet ${prefix}NAME = N;' lines found")
  endif()
  list(JOIN names ", " names)
  string(STRIP "${legend}" legend)
  set(${names_var} "${names}" PARENT_SCOPE)
  set(${legend_var} "${legend}" PARENT_SCOPE)
  set(${count_var} ${n} PARENT_SCOPE)
endfunction()
edgefly_wire_names(${CMAKE_CURRENT_SOURCE_DIR}/edgefly/msg/RelayStatus.idl STATE_
  RELAY_STATE_NAMES RELAY_STATE_LEGEND RELAY_STATE_COUNT)
edgefly_wire_names(${CMAKE_CURRENT_SOURCE_DIR}/edgefly/msg/MpcCommand.idl STATUS_
  COMMAND_STATUS_NAMES COMMAND_STATUS_LEGEND COMMAND_STATUS_COUNT)
configure_file(wire_names.hpp.in ${names_root}/edgefly/wire_names.hpp @ONLY)
add_library(edgefly_wire_names INTERFACE)
add_library(edgefly::wire_names ALIAS edgefly_wire_names)
target_include_directories(edgefly_wire_names INTERFACE $<BUILD_INTERFACE:${names_root}>)
