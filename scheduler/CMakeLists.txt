# citylod::scheduler: the TBB flow graph over buildings, sharding, resume journal, progress, manifest.
file(GLOB SCHEDULER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
citylod_add_module(NAME scheduler SOURCES ${SCHEDULER_SOURCES}
    PUBLIC_DEPS citylod::tiler citylod::config
    PRIVATE_DEPS TBB::tbb spdlog::spdlog nlohmann_json::nlohmann_json)
