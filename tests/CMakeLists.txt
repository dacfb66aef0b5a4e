# Tests mirror the sources: tests/engine/..., tests/sweep/..., tests/e2e/...
# pipeflow_test(NAME LABEL SOURCES...) builds one GoogleTest binary and registers its tests
# with ctest under LABEL (unit | validation | stress).
include(GoogleTest)
function(pipeflow_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pipeflow_sweep GTest::gtest GTest::gtest_main pipeflow_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

pipeflow_test(engine_unit_tests unit
  engine/scene_test.cpp engine/texture_test.cpp engine/init_test.cpp engine/neighbors_test.cpp
  engine/material_test.cpp engine/checkpoint_test.cpp)
pipeflow_test(engine_validation_tests validation
  engine/impact_validation_test.cpp engine/chung_ooi_test.cpp engine/pipe_validation_test.cpp)
pipeflow_test(db_unit_tests unit db/sqlite_test.cpp db/store_test.cpp)
target_link_libraries(db_unit_tests PRIVATE pipeflow_db)

# End-to-end: the binary itself (bad input, --help, JSON output).
add_test(NAME e2e_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/cli_test.sh $<TARGET_FILE:pipeflow>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(e2e_cli PROPERTIES LABELS unit)
pipeflow_test(sweep_unit_tests unit sweep/spec_test.cpp sweep/scene_run_test.cpp)

# End-to-end: a campaign killed with SIGKILL and resumed equals an uninterrupted one.
add_test(NAME e2e_campaign COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/campaign_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_campaign PROPERTIES LABELS unit TIMEOUT 600)
pipeflow_test(engine_stress_tests stress engine/stress_test.cpp)
add_test(NAME e2e_cluster COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/cluster_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_cluster PROPERTIES LABELS unit TIMEOUT 300)
