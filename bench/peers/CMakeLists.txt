find_package(CGAL REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB PEER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(citylod_peers ${PEER_SOURCES})
target_link_libraries(citylod_peers PRIVATE citylod::core citylod::synth CGAL::CGAL
                      meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json TBB::tbb)
# CGAL's and meshoptimizer's headers are not ours: only our own warnings apply.
citylod_set_warnings(citylod_peers)
