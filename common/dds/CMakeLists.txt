# The DDS adapter.
#   dcalnet_dds_api      vendor-free: QoS/transport YAML loaders, backend and event names, the
#                        contract every driver gets (endpoint.cpp: dispatch, replay, exception
#                        policy, matched-waits, malformed-sample skipping), the topic table
#   dcalnet_dds_cyclone  Cyclone DDS 0.10 driver (backends/cyclone/)
#   dcalnet_dds_fastdds  Fast DDS 2.9 driver (backends/fastdds/), if present
#   dcalnet_dds          dcalnet::dds — Participant::create dispatching to the drivers
# The message types themselves (structs, JSON, schemas, type registry) are dcalnet::msg (idl/).
# Each driver keeps its generated code and include directory on its own targets and is linked
# PRIVATE, so no vendor header reaches a service.

add_library(dcalnet_dds_api STATIC names.cpp qos.cpp transport.cpp endpoint.cpp)
add_library(dcalnet::dds_api ALIAS dcalnet_dds_api)
target_link_libraries(dcalnet_dds_api PUBLIC dcalnet::core dcalnet::msg dcalnet::config yaml-cpp spdlog::spdlog)
dcalnet_set_warnings(dcalnet_dds_api)

# OFF builds without the Fast DDS driver even when its folder exists (its factory is then a stub).
option(DCALNET_DDS_FASTDDS "Build the Fast DDS driver if common/dds/backends/fastdds/ exists" ON)

add_subdirectory(backends/cyclone)
if(DCALNET_DDS_FASTDDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/backends/fastdds/CMakeLists.txt)
  add_subdirectory(backends/fastdds)
endif()

add_library(dcalnet_dds STATIC participant.cpp)
add_library(dcalnet::dds ALIAS dcalnet_dds)
target_link_libraries(dcalnet_dds PUBLIC dcalnet_dds_api PRIVATE dcalnet_dds_cyclone)
if(TARGET dcalnet_dds_fastdds)
  target_link_libraries(dcalnet_dds PRIVATE dcalnet_dds_fastdds)
  target_compile_definitions(dcalnet_dds PUBLIC DCALNET_HAVE_FASTDDS=1)
else()
  # Keeps make_fastdds_driver linkable when the Fast DDS driver is not built.
  target_sources(dcalnet_dds PRIVATE fastdds_stub.cpp)
  target_compile_definitions(dcalnet_dds PUBLIC DCALNET_HAVE_FASTDDS=0)
endif()
dcalnet_set_warnings(dcalnet_dds)
