add_subdirectory(gen)
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/citylod/*.cpp)
add_executable(citylod ${CLI_SOURCES})
target_link_libraries(citylod PRIVATE citylod::core citylod::config citylod::tiler citylod::scheduler
                      citylod::synth citylod::gen CLI11::CLI11 spdlog::spdlog TBB::tbb)
# The commit (and a digest of uncommitted changes) goes into --version and manifests so outputs can
# be traced to the code that made them. It is read at every build, not at configure time: a commit
# or an edit since the last configure must not keep the old version. Only version.cpp sees it, so a
# new commit recompiles one small file, not the whole CLI.
set(CITYLOD_GIT_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/citylod_git_version.h)
add_custom_target(
    citylod_git_version
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CITYLOD_GIT_VERSION_HEADER}
            -P ${PROJECT_SOURCE_DIR}/cmake/GitVersion.cmake
    BYPRODUCTS ${CITYLOD_GIT_VERSION_HEADER}
    VERBATIM)
add_dependencies(citylod citylod_git_version)
set_source_files_properties(
    citylod/version.cpp
    PROPERTIES COMPILE_DEFINITIONS "CITYLOD_VERSION=\"${PROJECT_VERSION}\""
               INCLUDE_DIRECTORIES ${CMAKE_CURRENT_BINARY_DIR}/generated
               SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)
citylod_set_warnings(citylod)
if(CITYLOD_UNITY AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 inlines CLI11's CLI::detail::split deeper when several subcommands share a translation
    # unit and then warns of a null std::string inside libstdc++'s vector growth (a false positive:
    # the same code compiled file by file, and with clang, does not warn).
    target_compile_options(citylod PRIVATE -Wno-null-dereference)
endif()
# CLI11 is header-only and every subcommand includes it with spdlog and the JSON header: parsed once,
# they cut the CLI's compile time by more than half.
target_precompile_headers(citylod PRIVATE <CLI/CLI.hpp> <spdlog/spdlog.h> <nlohmann/json.hpp>)
install(TARGETS citylod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
