# citylod::synth: synthetic buildings with ground truth (tests, benchmarks, `citylod gen`). Core only.
file(GLOB SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
citylod_add_module(NAME synth SOURCES ${SYNTH_SOURCES} PUBLIC_DEPS citylod::core)
