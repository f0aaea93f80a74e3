# A project outside normpack's tree that uses the installed package: the
# shared normpack::normpack by default, normpack::normpack_static with
# NORMPACK_CONSUMER_STATIC.
cmake_minimum_required(VERSION 3.22)
project(normpack_consumer LANGUAGES CXX)
option(NORMPACK_CONSUMER_STATIC "Link normpack::normpack_static" OFF)
set(NORMPACK_VERSION "" CACHE STRING "The version to ask find_package for")
add_executable(consumer main.cpp)
if(NORMPACK_CONSUMER_STATIC)
  find_package(normpack ${NORMPACK_VERSION} EXACT CONFIG REQUIRED COMPONENTS static)
  target_link_libraries(consumer PRIVATE normpack::normpack_static)
else()
  find_package(normpack ${NORMPACK_VERSION} EXACT CONFIG REQUIRED)
  target_link_libraries(consumer PRIVATE normpack::normpack)
endif()
