# CGAL's Garland-Heckbert policies solve with Eigen.
find_package(CGAL REQUIRED)
find_package(Eigen3 3.1.0 REQUIRED)
include(CGAL_Eigen3_support)
find_package(meshoptimizer REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB PEER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Every tool of the comparison runs with the CLI's allocator settings and huge pages.
add_executable(citylod_peers ${PEER_SOURCES} ${PROJECT_SOURCE_DIR}/tools/citylod/allocator.cpp
                             ${PROJECT_SOURCE_DIR}/tools/citylod/huge_pages.cpp)
target_include_directories(citylod_peers PRIVATE ${PROJECT_SOURCE_DIR}/tools/citylod)
target_link_libraries(citylod_peers PRIVATE citylod::core citylod::synth CGAL::CGAL CGAL::Eigen3_support
                      meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json TBB::tbb)
# CGAL's and meshoptimizer's headers are not ours: only our own warnings apply.
citylod_set_warnings(citylod_peers)
target_compile_options(citylod_peers PRIVATE -Wno-maybe-uninitialized)  # Eigen inside CGAL, a GCC 12 false positive
