# citylod::scheduler: the TBB flow graph over buildings, sharding, resume journal, progress, manifest.
# TinyGLTF: Debian's libtinygltf-dev ships the compiled library, so no TU defines TINYGLTF_IMPLEMENTATION.
find_package(TinyGLTF CONFIG REQUIRED)
# OpenSSL: SHA-256 of inputs and parameters (run ids, resume journal keys).
find_package(OpenSSL REQUIRED)
file(GLOB SCHEDULER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
citylod_add_module(NAME scheduler SOURCES ${SCHEDULER_SOURCES}
    PUBLIC_DEPS citylod::tiler citylod::config
    PRIVATE_DEPS TBB::tbb spdlog::spdlog nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF OpenSSL::Crypto
                 ${GeographicLib_LIBRARIES})
target_include_directories(citylod_scheduler SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
