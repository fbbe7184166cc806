# landd for integrators: the portable core with its generated tables (landd::core) and the
# portable node layer (landd::node), for any C11 compiler, the host's or a cross one
# (cmake/arm-none-eabi.cmake for a Cortex-M4F). No Linux code: the SocketCAN node, the
# tests and tools stay with the Makefile. docs/porting.md says how a firmware uses it.
#
#   LANDD_GENERATE   OFF (default): compile the committed gen/. ON: run the generator at
#                    build time on LANDD_SPEC_DIR into <build>/gen (needs python3, jinja2,
#                    pyyaml), rerun whenever a spec file or the generator changes.
#   LANDD_SPEC_DIR   the spec folder for LANDD_GENERATE=ON (default: spec/ here).
#   LANDD_VEHICLES   the vehicles whose tables are built (default: every one of the spec);
#                    the others are left out (-DLANDD_OMIT_VEHICLE_<NAME>), as make VEHICLES=.
#   LANDD_WERROR     warnings are errors (the project's own CI sets it).
cmake_minimum_required(VERSION 3.16)
project(landd VERSION 0.1.0 LANGUAGES C)

option(LANDD_GENERATE "Run the generator on LANDD_SPEC_DIR at build time (OFF: use the committed gen/)" OFF)
set(LANDD_SPEC_DIR "${CMAKE_CURRENT_SOURCE_DIR}/spec" CACHE PATH "Spec folder for LANDD_GENERATE=ON")
set(LANDD_VEHICLES "" CACHE STRING "Vehicles to build, ;-separated (empty: all of the spec)")
option(LANDD_WERROR "Treat warnings as errors" OFF)

set(landd_root "${CMAKE_CURRENT_SOURCE_DIR}")

# --- the generated sources: which files, from where --------------------------------------
if(LANDD_GENERATE)
  find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter)
  get_filename_component(landd_spec "${LANDD_SPEC_DIR}" ABSOLUTE)
  set(landd_gen "${CMAKE_CURRENT_BINARY_DIR}/gen")
  file(GLOB landd_spec_files CONFIGURE_DEPENDS "${landd_spec}/*.yaml" "${landd_spec}/vehicles/*.yaml")
  file(GLOB landd_generator_files CONFIGURE_DEPENDS "${landd_root}/generator/*.py" "${landd_root}/generator/templates/*")
  # The vehicle names decide the output file names, so they are read at configure time
  # (and the configure reruns when a spec file is added, removed or changed).
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${landd_spec_files})
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
      "import sys; from generator.model import load_spec; print(';'.join(v.name for v in load_spec(sys.argv[1]).vehicles))"
      "${landd_spec}"
    WORKING_DIRECTORY "${landd_root}"  # python -c imports from the current folder: the generator's
    OUTPUT_VARIABLE landd_all_vehicles OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_VARIABLE landd_spec_error RESULT_VARIABLE landd_rc)
  if(NOT landd_rc EQUAL 0)
    message(FATAL_ERROR "landd: cannot read the spec in ${landd_spec}:\n${landd_spec_error}")
  endif()
else()
  set(landd_gen "${landd_root}/gen")
  file(GLOB landd_vehicle_sources RELATIVE "${landd_gen}" "${landd_gen}/landd_vehicle_*.c")
  set(landd_all_vehicles "")
  foreach(f IN LISTS landd_vehicle_sources)
    string(REGEX REPLACE "^landd_vehicle_(.*)\\.c$" "\\1" v "${f}")
    list(APPEND landd_all_vehicles "${v}")
  endforeach()
endif()
list(SORT landd_all_vehicles)

if(LANDD_VEHICLES STREQUAL "")
  set(landd_vehicles ${landd_all_vehicles})
else()
  set(landd_vehicles ${LANDD_VEHICLES})
  foreach(v IN LISTS landd_vehicles)
    if(NOT v IN_LIST landd_all_vehicles)
      message(FATAL_ERROR "landd: LANDD_VEHICLES names ${v}; the spec has: ${landd_all_vehicles}")
    endif()
  endforeach()
endif()

set(landd_gen_headers "${landd_gen}/landd_gen.h" "${landd_gen}/landd_frames.h" "${landd_gen}/landd_param_proto.h"
    "${landd_gen}/landd_limits.h" "${landd_gen}/landd_dronecan.h")
set(landd_gen_sources "${landd_gen}/landd_spec.c" "${landd_gen}/landd_frames.c" "${landd_gen}/landd_dronecan.c")
set(landd_omit_defs "")
foreach(v IN LISTS landd_all_vehicles)
  if(v IN_LIST landd_vehicles)
    list(APPEND landd_gen_sources "${landd_gen}/landd_vehicle_${v}.c")
  else()
    string(TOUPPER "${v}" up)
    list(APPEND landd_omit_defs "LANDD_OMIT_VEHICLE_${up}")
  endif()
endforeach()

if(LANDD_GENERATE)
  set(landd_gen_outputs ${landd_gen_headers} "${landd_gen}/landd_spec.c" "${landd_gen}/landd_frames.c"
      "${landd_gen}/landd_dronecan.c")
  foreach(v IN LISTS landd_all_vehicles)
    list(APPEND landd_gen_outputs "${landd_gen}/landd_vehicle_${v}.c")
  endforeach()
  # The generator leaves a file it would write the same untouched (so that nothing
  # recompiles), so the generated files cannot be the rule's outputs: they would stay older
  # than an edited spec file and the rule would run at every build. A stamp written after
  # each run is the output; the files are its byproducts, and only landd_generate runs it
  # (a rule listed by several targets runs once for each of them).
  set(landd_gen_stamp "${CMAKE_CURRENT_BINARY_DIR}/landd_generate.stamp")
  add_custom_command(
    OUTPUT "${landd_gen_stamp}"
    BYPRODUCTS ${landd_gen_outputs}
    COMMAND "${Python3_EXECUTABLE}" -m generator --spec "${landd_spec}" --out "${landd_gen}"
    COMMAND "${CMAKE_COMMAND}" -E touch "${landd_gen_stamp}"
    WORKING_DIRECTORY "${landd_root}"
    DEPENDS ${landd_spec_files} ${landd_generator_files}
    COMMENT "landd: generating tables and codecs from ${landd_spec}"
    VERBATIM)
  add_custom_target(landd_generate DEPENDS "${landd_gen_stamp}")
endif()

# --- the libraries -------------------------------------------------------------------------
set(landd_core_headers runtime/core/landd.h runtime/core/landd_codec.h runtime/core/landd_e2e.h runtime/core/landd_cmac.h)
set(landd_node_headers runtime/node/node.h runtime/node/node_loop.h runtime/node/node_port.h
    runtime/node/param_blob.h runtime/node/param_proto.h runtime/node/param_secure.h runtime/node/node_dc.h
    runtime/node/node_dc_svc.h runtime/node/landd_hex.h runtime/dronecan/dronecan_transport.h)

function(landd_options target)
  set_target_properties(${target} PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -pedantic -Wdouble-promotion
                           $<$<BOOL:${LANDD_WERROR}>:-Werror>)
  endif()
endfunction()

add_library(landd_core STATIC runtime/core/landd.c runtime/core/landd_codec.c runtime/core/landd_e2e.c runtime/core/landd_cmac.c
            ${landd_gen_sources} ${landd_core_headers} ${landd_gen_headers})
add_library(landd::core ALIAS landd_core)
landd_options(landd_core)
target_include_directories(landd_core PUBLIC
  "$<BUILD_INTERFACE:${landd_root}/runtime/core>" "$<BUILD_INTERFACE:${landd_gen}>"
  "$<INSTALL_INTERFACE:include/landd>")
# The omissions change what landd_gen.h declares: users of the headers see them too.
target_compile_definitions(landd_core PUBLIC ${landd_omit_defs})
if(NOT MSVC)
  target_link_libraries(landd_core PUBLIC m) # sqrtf, floorf, roundf
endif()
if(LANDD_GENERATE)
  add_dependencies(landd_core landd_generate)
endif()

add_library(landd_node STATIC runtime/node/node.c runtime/node/node_loop.c runtime/node/param_blob.c
            runtime/node/param_proto.c runtime/node/param_secure.c runtime/node/landd_hex.c
            runtime/node/node_dc.c runtime/node/node_dc_out.c runtime/node/node_dc_svc.c
            runtime/dronecan/dronecan_transport.c
            ${landd_node_headers})
add_library(landd::node ALIAS landd_node)
landd_options(landd_node)
target_include_directories(landd_node PUBLIC
  "$<BUILD_INTERFACE:${landd_root}/runtime/node>" "$<BUILD_INTERFACE:${landd_root}/runtime/dronecan>"
  "$<INSTALL_INTERFACE:include/landd>")
target_link_libraries(landd_node PUBLIC landd_core)
set_target_properties(landd_core PROPERTIES EXPORT_NAME core)
set_target_properties(landd_node PROPERTIES EXPORT_NAME node)

# --- install: libraries, headers, and a package for find_package(landd) ----------------------
include(GNUInstallDirs)
install(TARGETS landd_core landd_node EXPORT landdTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${landd_core_headers} ${landd_node_headers} ${landd_gen_headers}
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/landd)
install(EXPORT landdTargets NAMESPACE landd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/landd
        FILE landdConfig.cmake)
