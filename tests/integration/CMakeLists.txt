# End-to-end tests of the citylod executable: exit codes, one-line errors, no partial outputs.
file(GLOB INTEGRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(integration_tests ${INTEGRATION_SOURCES})
target_link_libraries(integration_tests PRIVATE citylod_test_support citylod::core citylod::synth
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(integration_tests PRIVATE CITYLOD_EXE="$<TARGET_FILE:citylod>")
add_dependencies(integration_tests citylod)
citylod_set_warnings(integration_tests)
target_precompile_headers(integration_tests PRIVATE <gtest/gtest.h> <nlohmann/json.hpp>)
citylod_discover_tests(integration_tests "integration;cli" 600)

# The exported package works for a downstream project.
add_test(NAME install.find_package_consumer
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.find_package_consumer PROPERTIES LABELS "integration;install" TIMEOUT 300)
