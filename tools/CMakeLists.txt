add_subdirectory(gen)
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/citylod/*.cpp)
add_executable(citylod ${CLI_SOURCES})
target_link_libraries(citylod PRIVATE citylod::core citylod::config citylod::tiler citylod::scheduler
                      citylod::synth citylod::gen CLI11::CLI11 spdlog::spdlog TBB::tbb)
target_compile_definitions(citylod PRIVATE CITYLOD_VERSION="${PROJECT_VERSION}"
                           CITYLOD_GIT_HASH="${CITYLOD_GIT_HASH}")
citylod_set_warnings(citylod)
# CLI11 is header-only and every subcommand includes it with spdlog and the JSON header: parsed once,
# they cut the CLI's compile time by more than half.
target_precompile_headers(citylod PRIVATE <CLI/CLI.hpp> <spdlog/spdlog.h> <nlohmann/json.hpp>)
install(TARGETS citylod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
