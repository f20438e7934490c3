add_subdirectory(gen)
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/citylod/*.cpp)
add_executable(citylod ${CLI_SOURCES})
target_link_libraries(citylod PRIVATE citylod::core citylod::config citylod::tiler citylod::scheduler
                      citylod::synth citylod::gen CLI11::CLI11 spdlog::spdlog TBB::tbb)
target_compile_definitions(citylod PRIVATE CITYLOD_VERSION="${PROJECT_VERSION}"
                           CITYLOD_GIT_HASH="${CITYLOD_GIT_HASH}")
citylod_set_warnings(citylod)
install(TARGETS citylod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
