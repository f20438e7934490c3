# citylod::tiler: city input (tiled exports, georeference sidecars), seam welding, building split.
file(GLOB TILER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
citylod_add_module(NAME tiler SOURCES ${TILER_SOURCES}
    PUBLIC_DEPS citylod::core
    PRIVATE_DEPS GDAL::GDAL TBB::tbb ${GeographicLib_LIBRARIES})
target_include_directories(citylod_tiler SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
