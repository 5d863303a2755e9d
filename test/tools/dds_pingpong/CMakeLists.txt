add_executable(edgefly-dds-pingpong main.cpp)
target_link_libraries(edgefly-dds-pingpong PRIVATE edgefly::common edgefly::stats CLI11::CLI11 edgefly_warnings)
set_target_properties(edgefly-dds-pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
