# Fails unless CITATION.cff's `version:` is VERSION (project()'s).
file(STRINGS "${FILE}" lines REGEX "^version:")
if(NOT lines MATCHES "^version: *\"?([^\" ]+)\"?")
  message(FATAL_ERROR "${FILE}: no version line")
endif()
if(NOT CMAKE_MATCH_1 STREQUAL VERSION)
  message(FATAL_ERROR "${FILE} says version ${CMAKE_MATCH_1}, CMakeLists.txt's project() ${VERSION}")
endif()
