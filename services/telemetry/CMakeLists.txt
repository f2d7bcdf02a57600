# dcalnet-telemetry: the pure core (unit-tested without DDS) and, with DDS, the service.
add_library(dcalnet_svc_telemetry_core STATIC telemetry_core.cpp)
add_library(dcalnet::svc_telemetry_core ALIAS dcalnet_svc_telemetry_core)
target_include_directories(dcalnet_svc_telemetry_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(dcalnet_svc_telemetry_core
  PUBLIC dcalnet::core dcalnet::trajectory dcalnet::scenario nlohmann_json::nlohmann_json
  PRIVATE dcalnet::warnings)

if(DCALNET_BUILD_DDS AND TARGET dcalnet::dds AND TARGET dcalnet::experiment AND TARGET dcalnet::linkemu)
  add_library(dcalnet_svc_telemetry STATIC telemetry_service.cpp)
  target_link_libraries(dcalnet_svc_telemetry
    PUBLIC dcalnet::svc_telemetry_core dcalnet::svc_dds PRIVATE dcalnet::warnings)
  add_executable(dcalnet_telemetry_exe main.cpp)
  set_target_properties(dcalnet_telemetry_exe PROPERTIES
    OUTPUT_NAME dcalnet-telemetry RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_link_libraries(dcalnet_telemetry_exe PRIVATE dcalnet_svc_telemetry dcalnet::warnings)
endif()
