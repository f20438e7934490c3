cmake_minimum_required(VERSION 3.25)
project(citylod VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Feature-preserving simplification of city meshes into georeferenced building LODs")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CITYLOD_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(CITYLOD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CITYLOD_BUILD_BENCH "Build the Google Benchmark targets under bench/" ON)
option(CITYLOD_BENCH_PEERS "Build the peer comparison benchmark (CGAL, meshoptimizer; GPL, never installed)" OFF)
option(CITYLOD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CITYLOD_CORE_ONLY "Build only citylod::core and its tests (checks the core stands alone)" OFF)
option(CITYLOD_FUZZ "Build the libFuzzer targets under fuzz/ (clang; the `asan` preset)" OFF)
option(CITYLOD_UNITY "Unity build: a few large translation units per target (one-shot builds: CI, make test)" OFF)

# Most of a clean build is parsing the same JSON, OpenMesh, GDAL and GoogleTest headers in every
# file; batches of 8 parse them once per batch (about half the CPU time). Off for development,
# where an edit would recompile its whole batch. Names at namespace scope of a .cpp (anonymous
# namespaces included) must then be unique within their target.
if(CITYLOD_UNITY)
    set(CMAKE_UNITY_BUILD ON)
    set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CitylodModule)
include(GNUInstallDirs)

find_package(OpenMesh REQUIRED)
find_package(TBB REQUIRED)

if(CITYLOD_SANITIZE OR CITYLOD_FUZZ)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
endif()
if(CITYLOD_FUZZ)
    # Coverage instrumentation everywhere, libFuzzer's main only in the fuzz executables; the unit
    # tests of the same tree link the sanitizer runtime's no-op coverage callbacks.
    add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(core)
add_subdirectory(tools/synth)
if(NOT CITYLOD_CORE_ONLY)
    find_package(GDAL CONFIG REQUIRED)
    list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
    find_package(GeographicLib REQUIRED)
    find_package(spdlog REQUIRED)
    find_package(nlohmann_json REQUIRED)
    find_package(CLI11 REQUIRED)
    add_subdirectory(config)
    add_subdirectory(tiler)
    add_subdirectory(scheduler)
    add_subdirectory(tools)
endif()

if(CITYLOD_BUILD_TESTS)
    enable_testing()
    find_package(GTest REQUIRED)
    include(GoogleTest)
    add_subdirectory(tests)
endif()

if(CITYLOD_FUZZ)
    add_subdirectory(fuzz)
endif()

if(CITYLOD_BUILD_BENCH AND NOT CITYLOD_CORE_ONLY)
    find_package(benchmark REQUIRED)
    add_subdirectory(bench)
endif()

# Exported package: find_package(citylod) gives citylod::core (and the other modules when installed).
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/citylodConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/citylodConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/citylod)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/citylodConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(EXPORT citylodTargets NAMESPACE citylod:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/citylod)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/citylodConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/citylodConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/citylod)
