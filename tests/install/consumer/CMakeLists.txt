# A project outside the tree that uses an installed softik through
# find_package(softik): what a lab's own tool would do.
cmake_minimum_required(VERSION 3.25)
project(softik_consumer LANGUAGES CXX)
find_package(softik REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE softik::core softik::models)
