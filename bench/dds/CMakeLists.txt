# DDS round-trip benchmarks (plain executables, not tests; run_pingpong.sh runs them together):
#   bench_pingpong        through the dcalnet adapter, every vendor pair, listener or waitset path
#   raw_fastdds_pingpong  the Fast DDS vendor API alone, the reference for the adapter's Fast DDS
#                         figures
#   raw_cyclone_pingpong  the Cyclone C API alone with the adapter's type, QoS and domain
#                         configuration: the like-for-like reference next to Cyclone's ddsperf
if(NOT TARGET dcalnet::dds)
  return()
endif()
add_executable(bench_pingpong bench_pingpong.cpp)
target_link_libraries(bench_pingpong PRIVATE dcalnet::dds CLI11::CLI11)
dcalnet_set_warnings(bench_pingpong)

if(TARGET dcalnet_dds_fastdds)
  # Its own fastddsgen output of the same IDL (the same JointState type and wire size).
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/raw_fastdds)
  set(_src ${_gen}/dcalnet.cxx ${_gen}/dcalnetPubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${_src} ${_gen}/dcalnet.h ${_gen}/dcalnetPubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen} ${_gen}/tmp
    COMMAND ${DCALNET_FASTDDSGEN} -replace -d ${_gen} -t ${_gen}/tmp ${PROJECT_SOURCE_DIR}/idl/dcalnet.idl
    DEPENDS ${PROJECT_SOURCE_DIR}/idl/dcalnet.idl
    COMMENT "fastddsgen: idl/dcalnet.idl -> raw_fastdds_pingpong's types"
    VERBATIM)
  set_source_files_properties(${_src} PROPERTIES GENERATED TRUE COMPILE_OPTIONS "-w")
  add_executable(raw_fastdds_pingpong raw_fastdds_pingpong.cpp ${_src})
  target_include_directories(raw_fastdds_pingpong SYSTEM PRIVATE ${_gen})
  target_link_libraries(raw_fastdds_pingpong PRIVATE fastrtps fastcdr CLI11::CLI11)
  dcalnet_set_warnings(raw_fastdds_pingpong)
endif()

if(TARGET dcalnet_dds_cyclone_idl)
  # The driver's own idlc output (the same JointState descriptor and wire size).
  add_executable(raw_cyclone_pingpong raw_cyclone_pingpong.cpp)
  target_link_libraries(raw_cyclone_pingpong PRIVATE dcalnet_dds_cyclone_idl CycloneDDS::ddsc CLI11::CLI11)
  dcalnet_set_warnings(raw_cyclone_pingpong)
endif()
