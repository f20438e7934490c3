# Benchmarks: Google Benchmark executables, one per stage, not part of the default test run.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${BENCH_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE citylod::core citylod::synth benchmark::benchmark TBB::tbb)
    citylod_set_warnings(${name})
endforeach()

# The city benchmark's baseline (scripts/bench-city.sh): the core on every building of a city in a
# serial loop, to set the scheduler's run against.
# The baseline runs with the CLI's allocator settings, so the comparison is of the scheduler alone.
add_executable(bench_city_core city_core_loop.cpp ${PROJECT_SOURCE_DIR}/tools/citylod/allocator.cpp
                               ${PROJECT_SOURCE_DIR}/tools/citylod/huge_pages.cpp)
target_include_directories(bench_city_core PRIVATE ${PROJECT_SOURCE_DIR}/tools/citylod)
target_link_libraries(bench_city_core PRIVATE citylod::scheduler citylod::config citylod::tiler
                      citylod::core TBB::tbb)
citylod_set_warnings(bench_city_core)

# The peer comparison links CGAL (GPL) and meshoptimizer: off by default, never installed, never
# linked into a library.
if(CITYLOD_BENCH_PEERS)
    add_subdirectory(peers)
endif()
