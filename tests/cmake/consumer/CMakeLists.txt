# A firmware-like user of landd (tests/cmake/run): either the source tree added as a
# subdirectory (LANDD_SOURCE_DIR) or an installed landd found with find_package.
cmake_minimum_required(VERSION 3.16)
project(landd_consumer LANGUAGES C)
if(LANDD_SOURCE_DIR)
  add_subdirectory("${LANDD_SOURCE_DIR}" landd)
else()
  find_package(landd CONFIG REQUIRED)
endif()
add_executable(consumer main.c)
set_target_properties(consumer PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(consumer PRIVATE landd::node)
