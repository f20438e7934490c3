# citylod::config: the run configuration, its JSON schema, parsing and validation.
file(GLOB CONFIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
citylod_add_module(NAME config SOURCES ${CONFIG_SOURCES}
    PUBLIC_DEPS citylod::core nlohmann_json::nlohmann_json)
