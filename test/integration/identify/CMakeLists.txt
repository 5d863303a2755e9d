# edgefly-identify on a real recorded flight, then a second flight with the identified model.
if(TARGET edgefly-identify)
  add_test(NAME integration.identify.figure8
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/identify_flight.sh)
  set_tests_properties(integration.identify.figure8 PROPERTIES LABELS integration TIMEOUT 400 RUN_SERIAL TRUE
    ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin;EDGEFLY_IDENTIFY=$<TARGET_FILE:edgefly-identify>")
endif()
