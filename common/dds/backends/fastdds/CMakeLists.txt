# Fast DDS 2.9 driver of the DDS adapter (static library dcalnet_dds_fastdds).
# The topic types are generated from idl/dcalnet.idl by fastddsgen at build time into the build tree;
# their include directory stays PRIVATE to this target because Cyclone's idlc emits a header of the
# same name. The converters between fastddsgen's classes and the plain structs are generated from
# the same IDL by idl/codegen (fastdds_types_gen.cpp). Nothing generated is committed.
include(${PROJECT_SOURCE_DIR}/cmake/DcalnetIdlgen.cmake)
find_program(DCALNET_FASTDDSGEN fastddsgen REQUIRED)

set(_fdds_idl ${PROJECT_SOURCE_DIR}/idl/dcalnet.idl)
set(_fdds_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_fdds_gen_sources ${_fdds_gen}/dcalnet.cxx ${_fdds_gen}/dcalnetPubSubTypes.cxx)
set(_fdds_gen_headers ${_fdds_gen}/dcalnet.h ${_fdds_gen}/dcalnetPubSubTypes.h)

# fastddsgen refuses a missing output dir; its own temp dir is per build tree so that concurrent
# builds (several build dirs on one machine) never share preprocessor scratch files.
add_custom_command(
  OUTPUT ${_fdds_gen_sources} ${_fdds_gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_fdds_gen} ${_fdds_gen}/tmp
  COMMAND ${DCALNET_FASTDDSGEN} -replace -d ${_fdds_gen} -t ${_fdds_gen}/tmp ${_fdds_idl}
  DEPENDS ${_fdds_idl}
  COMMENT "fastddsgen: idl/dcalnet.idl -> Fast DDS types"
  VERBATIM)

set(_conv ${CMAKE_CURRENT_BINARY_DIR}/conv/fastdds_types_gen.cpp)
dcalnet_idlgen(EMIT fastdds OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/conv OUTPUTS ${_conv})

add_library(dcalnet_dds_fastdds STATIC
  fastdds_driver.cpp
  ${_conv}
  fastdds_qos.cpp
  fastdds_shm.cpp
  ${_fdds_gen_sources})
add_library(dcalnet::dds_fastdds ALIAS dcalnet_dds_fastdds)

# Generated code is vendor code: compiled without our warnings; its headers are SYSTEM for ours.
set_source_files_properties(${_fdds_gen_sources} PROPERTIES GENERATED TRUE COMPILE_OPTIONS "-w")
target_include_directories(dcalnet_dds_fastdds SYSTEM PRIVATE ${_fdds_gen})
target_include_directories(dcalnet_dds_fastdds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dcalnet_dds_fastdds
  PUBLIC dcalnet_dds_api
  PRIVATE fastrtps fastcdr spdlog::spdlog dcalnet::warnings)
set_target_properties(dcalnet_dds_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)
