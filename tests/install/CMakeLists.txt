cmake_minimum_required(VERSION 3.25)
# A downstream project: find_package(citylod) and link citylod::core, as the README shows.
project(citylod_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(citylod REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE citylod::core)
