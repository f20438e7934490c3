add_subdirectory(gen)
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/citylod/*.cpp)
add_executable(citylod ${CLI_SOURCES})
target_link_libraries(citylod PRIVATE citylod::core citylod::config citylod::tiler citylod::scheduler
                      citylod::synth citylod::gen CLI11::CLI11 spdlog::spdlog TBB::tbb)
# Only version.cpp sees the commit hash, so a new commit recompiles one small file, not the whole CLI.
set_source_files_properties(
    citylod/version.cpp
    PROPERTIES COMPILE_DEFINITIONS "CITYLOD_VERSION=\"${PROJECT_VERSION}\";CITYLOD_GIT_HASH=\"${CITYLOD_GIT_HASH}\""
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
