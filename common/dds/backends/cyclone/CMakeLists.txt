# Cyclone DDS 0.10 driver (C API). idlc generates C types from idl/dcalnet.idl at build time into
# this directory's build folder; the generated code is compiled once, into dcalnet_dds_cyclone_idl
# (without our warning flags: it is vendor output), and linked PRIVATE (idlc_generate's INTERFACE
# library compiled into two consumers gives "multiple definition of *_desc"). Its include
# directory (which holds a "dcalnet.h" like Fast DDS's does) stays on these targets only.
# The converters between idlc's types and the plain structs are generated from the same IDL by
# idl/codegen (cyclone_types_gen.cpp).
include(${PROJECT_SOURCE_DIR}/cmake/DcalnetIdlgen.cmake)
idlc_generate(TARGET dcalnet_dds_cyclone_idlgen FILES ${PROJECT_SOURCE_DIR}/idl/dcalnet.idl)

add_library(dcalnet_dds_cyclone_idl STATIC)
target_link_libraries(dcalnet_dds_cyclone_idl PRIVATE dcalnet_dds_cyclone_idlgen PUBLIC CycloneDDS::ddsc)
target_include_directories(dcalnet_dds_cyclone_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(dcalnet_dds_cyclone_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(_conv ${CMAKE_CURRENT_BINARY_DIR}/conv/cyclone_types_gen.cpp)
dcalnet_idlgen(EMIT cyclone OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/conv OUTPUTS ${_conv})

add_library(dcalnet_dds_cyclone STATIC cyclone_driver.cpp ${_conv})
target_include_directories(dcalnet_dds_cyclone PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dcalnet_dds_cyclone PUBLIC dcalnet_dds_api PRIVATE dcalnet_dds_cyclone_idl CycloneDDS::ddsc)
dcalnet_set_warnings(dcalnet_dds_cyclone)

# DDS Security: Cyclone's builtin plugins are shared objects loaded by full path (Debian puts them
# in a private folder, not on the loader's path). Found here, compiled in as that folder.
find_library(DCALNET_CYCLONE_SECURITY_AUTH NAMES dds_security_auth
  PATH_SUFFIXES libddsc0debian HINTS ${CycloneDDS_DIR}/../.. ${CycloneDDS_DIR}/../../..)
if(DCALNET_CYCLONE_SECURITY_AUTH)
  get_filename_component(_sec_dir ${DCALNET_CYCLONE_SECURITY_AUTH} DIRECTORY)
  target_compile_definitions(dcalnet_dds_cyclone PRIVATE DCALNET_CYCLONE_SECURITY_DIR="${_sec_dir}")
else()
  message(WARNING "Cyclone DDS security plugins not found: secured participants on Cyclone will be refused")
endif()
