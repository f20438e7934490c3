# libFuzzer targets (clang only; the `asan` preset). The libraries are built with
# -fsanitize=fuzzer-no-link,address,undefined by the root CMakeLists.txt when CITYLOD_FUZZ is on;
# only the fuzz executables link libFuzzer's main. `fuzz_targets` builds them all, `make fuzz`
# (scripts/fuzz.sh) runs each on its seed corpus in fuzz/corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CITYLOD_FUZZ needs clang (libFuzzer): use the `asan` preset")
endif()

add_custom_target(fuzz_targets)

function(citylod_add_fuzzer name source)
    add_executable(${name} ${source})
    # tests/support: the pipeline input layout is shared with the regression unit test.
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                               ${PROJECT_SOURCE_DIR}/tests/support)
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    citylod_set_warnings(${name})
    add_dependencies(fuzz_targets ${name})
endfunction()

foreach(format obj ply off stl)
    citylod_add_fuzzer(fuzz_${format} fuzz_reader.cpp citylod::core)
    target_compile_definitions(fuzz_${format} PRIVATE CITYLOD_FUZZ_FORMAT=${format})
endforeach()
citylod_add_fuzzer(fuzz_pipeline fuzz_pipeline.cpp citylod::core TBB::tbb)

# The config parser and the tiler's georeference sidecars, when those modules are built.
if(TARGET citylod_config)
    citylod_add_fuzzer(fuzz_config fuzz_config.cpp citylod::config)
endif()
if(TARGET citylod_tiler)
    citylod_add_fuzzer(fuzz_metadata_xml fuzz_metadata_xml.cpp citylod::tiler)
endif()
