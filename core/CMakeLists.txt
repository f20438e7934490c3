# citylod::core: the pure library (mesh, I/O, filter, segment, collapse, simplify, metrics).
# Depends on OpenMesh (public: Mesh is an OpenMesh type) and TBB's parallel_for only.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
citylod_add_module(NAME core
    SOURCES ${CORE_SOURCES}
    PUBLIC_DEPS OpenMeshCore
    PRIVATE_DEPS TBB::tbb)
target_compile_definitions(citylod_core PUBLIC _USE_MATH_DEFINES)
