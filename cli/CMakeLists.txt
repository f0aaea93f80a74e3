find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PNG REQUIRED)  # normpack frontier --png

# Every cli/*.cpp: main.cpp, the subcommand table (subcommands.cpp), one
# subcommand (cmd_*.cpp), or one helper module of the file commands.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(normpack_cli ${cli_sources})
set_target_properties(normpack_cli PROPERTIES OUTPUT_NAME normpack)
target_compile_options(normpack_cli PRIVATE -Wall -Wextra)
target_include_directories(normpack_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(normpack_cli PRIVATE normpack::normpack_static CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb PNG::PNG
                      normpack_render)
# CLI11 and nlohmann/json are heavy; every subcommand includes them.
target_precompile_headers(normpack_cli PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp>)
install(TARGETS normpack_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# normpack bench: meshoptimizer and Draco's octahedral coders beside normpack's,
# when installed (Draco: only its header-only octahedral toolbox).
find_package(meshoptimizer CONFIG QUIET)
find_package(draco CONFIG QUIET)
if(meshoptimizer_FOUND)
  target_link_libraries(normpack_cli PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(normpack_cli PRIVATE NORMPACK_HAVE_MESHOPTIMIZER=1)
endif()
if(draco_FOUND)
  target_include_directories(normpack_cli PRIVATE ${draco_INCLUDE_DIRS} /usr/include)
  target_compile_definitions(normpack_cli PRIVATE NORMPACK_HAVE_DRACO=1)
endif()
