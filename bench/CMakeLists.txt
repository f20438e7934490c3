# Benchmarks: Google Benchmark executables, one per stage, not part of the default test run.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${BENCH_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE citylod::core citylod::synth benchmark::benchmark TBB::tbb)
    citylod_set_warnings(${name})
endforeach()

# The peer comparison links CGAL (GPL) and meshoptimizer: off by default, never installed, never
# linked into a library.
if(CITYLOD_BENCH_PEERS)
    add_subdirectory(peers)
endif()
