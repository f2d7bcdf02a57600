# Cyclone DDS 0.10 backend (C API). idlc generates C types from idl/dcalnet.idl at build time into
# this directory's build folder; the generated code is compiled once, into dcalnet_dds_cyclone_idl
# (without our warning flags: it is vendor output), and linked PRIVATE (ENVIRONMENT.md pitfall 2).
# Its include directory (which holds a "dcalnet.h" like Fast DDS's does) stays on these two
# targets only (pitfall 3).
idlc_generate(TARGET dcalnet_dds_cyclone_idlgen FILES ${PROJECT_SOURCE_DIR}/idl/dcalnet.idl)

add_library(dcalnet_dds_cyclone_idl STATIC)
target_link_libraries(dcalnet_dds_cyclone_idl PRIVATE dcalnet_dds_cyclone_idlgen PUBLIC CycloneDDS::ddsc)
target_include_directories(dcalnet_dds_cyclone_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(dcalnet_dds_cyclone_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(dcalnet_dds_cyclone STATIC cyclone_participant.cpp)
target_link_libraries(dcalnet_dds_cyclone PUBLIC dcalnet_dds_api PRIVATE dcalnet_dds_cyclone_idl CycloneDDS::ddsc)
dcalnet_set_warnings(dcalnet_dds_cyclone)
