# edgefly_types: the Eigen-only domain types every core uses (no DDS).
add_library(edgefly_types INTERFACE)
add_library(edgefly::types ALIAS edgefly_types)
target_include_directories(edgefly_types INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_types INTERFACE Eigen3::Eigen)
