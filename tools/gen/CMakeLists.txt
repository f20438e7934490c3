# citylod::gen: ground-truth test data beyond single synthetic buildings: real LoD2 buildings read
# from CityJSON and tiled, georeferenced city exports with footprints (tests, sample city,
# `citylod gen`). GEOS (a dependency of GDAL) gives the constrained Delaunay triangulation.
find_package(GEOS CONFIG REQUIRED)
file(GLOB GEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
citylod_add_module(NAME gen SOURCES ${GEN_SOURCES}
    PUBLIC_DEPS citylod::core citylod::synth
    PRIVATE_DEPS GDAL::GDAL GEOS::geos_c nlohmann_json::nlohmann_json)
