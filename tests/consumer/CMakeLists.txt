# A project outside normpack's tree that uses the installed package.
cmake_minimum_required(VERSION 3.22)
project(normpack_consumer LANGUAGES CXX)
find_package(normpack 0.4 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE normpack::normpack)
