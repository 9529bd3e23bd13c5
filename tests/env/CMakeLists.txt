target_sources(gto_tests PRIVATE forest_test.cpp scenario_test.cpp clearance_test.cpp clearance_batch_test.cpp)
# Scenario files the tests load, by absolute path.
target_compile_definitions(gto_tests PRIVATE GTO_ENV_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
