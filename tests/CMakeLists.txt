# One GoogleTest executable per module; every test carries a type label (unit, integration, cluster)
# and a module label, and a timeout so a hang fails instead of stalling CI.
add_library(citylod_test_support INTERFACE)
target_include_directories(citylod_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(citylod_test_support INTERFACE
    CITYLOD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    CITYLOD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    CITYLOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `unit_tests` builds every unit-test executable (the sanitizer run builds only these).
add_custom_target(unit_tests)

# Discovers the GoogleTest cases of \p name with a timeout and the labels \p labels (a list). The
# labels are set by a script ctest reads after the discovered tests: gtest_discover_tests writes its
# PROPERTIES unquoted, which splits a list of labels and lost every property after it. Tests named in
# slow_tests.cmake (by name, or by a pattern of citylod_slow_test_patterns) get the label `slow` too.
# NO_PRETTY_VALUES: a parameter's value printed as bytes would put stack garbage in the test name.
function(citylod_discover_tests name labels timeout)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES TIMEOUT ${timeout})
    set(labels_script ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    set(slow_list ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/slow_tests.cmake)
    file(WRITE ${labels_script}
         "if(${name}_TESTS)\n"
         "  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${labels}\")\n"
         "  include(\"${slow_list}\")\n"
         "  foreach(test IN LISTS ${name}_TESTS)\n"
         "    list(FIND citylod_slow_tests \${test} slow_index)\n"
         "    foreach(pattern IN LISTS citylod_slow_test_patterns)\n"
         "      if(test MATCHES \"\${pattern}\")\n"
         "        set(slow_index 0)\n"
         "      endif()\n"
         "    endforeach()\n"
         "    if(NOT slow_index EQUAL -1)\n"
         "      set_tests_properties(\${test} PROPERTIES LABELS \"${labels};slow\")\n"
         "    endif()\n"
         "  endforeach()\n"
         "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_script})
endfunction()

function(citylod_add_test_exe name dir labels)
    file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(NOT sources)
        return()
    endif()
    add_executable(${name} ${sources})
    target_link_libraries(${name} PRIVATE citylod_test_support GTest::gtest GTest::gtest_main ${ARGN})
    citylod_set_warnings(${name})
    # GoogleTest and OpenMesh's mesh templates are most of each test file's compile time.
    target_precompile_headers(${name} PRIVATE <gtest/gtest.h>
                              <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>)
    citylod_discover_tests(${name} "${labels}" 300)
    add_dependencies(unit_tests ${name})
endfunction()

citylod_add_test_exe(core_tests ${CMAKE_CURRENT_SOURCE_DIR}/unit/core "unit;core"
    citylod::core citylod::synth TBB::tbb)
if(NOT CITYLOD_CORE_ONLY)
    citylod_add_test_exe(config_tests ${CMAKE_CURRENT_SOURCE_DIR}/unit/config "unit;config" citylod::config)
    citylod_add_test_exe(tiler_tests ${CMAKE_CURRENT_SOURCE_DIR}/unit/tiler "unit;tiler" citylod::tiler
        citylod::synth citylod::gen GDAL::GDAL nlohmann_json::nlohmann_json TBB::tbb)
    citylod_add_test_exe(gen_tests ${CMAKE_CURRENT_SOURCE_DIR}/unit/gen "unit;gen" citylod::gen
        citylod::synth GDAL::GDAL)
    citylod_add_test_exe(scheduler_tests ${CMAKE_CURRENT_SOURCE_DIR}/unit/scheduler "unit;scheduler"
        citylod::scheduler citylod::synth nlohmann_json::nlohmann_json TBB::tbb
        ${GeographicLib_LIBRARIES})
    target_include_directories(scheduler_tests SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
    # The scheduler's own internals (progress reporter) are tested directly.
    target_include_directories(scheduler_tests PRIVATE ${PROJECT_SOURCE_DIR}/scheduler/src)
    # The output tests that run external validators (node) also carry the integration label.
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
        ${CMAKE_CURRENT_SOURCE_DIR}/unit/scheduler/integration_labels.cmake)
    # The CLI's restart for huge pages, through a probe program that starts the way citylod does.
    add_executable(huge_pages_probe ${CMAKE_CURRENT_SOURCE_DIR}/unit/tools/probe/huge_pages_probe.cpp
                                    ${PROJECT_SOURCE_DIR}/tools/citylod/huge_pages.cpp)
    target_include_directories(huge_pages_probe PRIVATE ${PROJECT_SOURCE_DIR}/tools/citylod)
    citylod_set_warnings(huge_pages_probe)
    citylod_add_test_exe(tools_tests ${CMAKE_CURRENT_SOURCE_DIR}/unit/tools "unit;tools")
    target_include_directories(tools_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/citylod)
    target_compile_definitions(tools_tests PRIVATE CITYLOD_PROBE="$<TARGET_FILE:huge_pages_probe>")
    add_dependencies(tools_tests huge_pages_probe)
    add_subdirectory(integration)
endif()

# The version outputs carry follows every commit and edit (cmake/GitVersion.cmake).
add_test(NAME build.git_version
         COMMAND ${CMAKE_COMMAND} -DSCRIPT=${PROJECT_SOURCE_DIR}/cmake/GitVersion.cmake
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/git_version_test -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/build/git_version_test.cmake)
set_tests_properties(build.git_version PROPERTIES LABELS "unit" TIMEOUT 60)

# The dependency rule of the architecture, checked on the sources (label lint).
add_test(NAME lint.layering COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layering.sh)
set_tests_properties(lint.layering PROPERTIES LABELS "lint" TIMEOUT 60)

# A real single-node Slurm cluster (installed from Debian's packages when missing) running the
# shards of `citylod run --shard auto` and the dependent merge (label cluster; docs/cluster.md).
if(NOT CITYLOD_CORE_ONLY)
    add_test(NAME cluster.slurm_shards
             COMMAND ${PROJECT_SOURCE_DIR}/tests/cluster/slurm_shards_test.sh $<TARGET_FILE:citylod>)
    set_tests_properties(cluster.slurm_shards PROPERTIES LABELS "cluster;scheduler" TIMEOUT 600
                         SKIP_RETURN_CODE 77 RUN_SERIAL ON)
endif()
