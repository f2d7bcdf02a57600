# dcalnet-monitor: the pure core (unit-tested without DDS) and, with DDS, the service.
add_library(dcalnet_svc_monitor_core STATIC monitor_core.cpp)
add_library(dcalnet::svc_monitor_core ALIAS dcalnet_svc_monitor_core)
target_include_directories(dcalnet_svc_monitor_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(dcalnet_svc_monitor_core
  PUBLIC dcalnet::core dcalnet::model dcalnet::trajectory dcalnet::analysis dcalnet::scenario
         dcalnet::sim nlohmann_json::nlohmann_json
  PRIVATE dcalnet::warnings)

if(DCALNET_BUILD_DDS AND TARGET dcalnet::dds AND TARGET dcalnet::experiment AND TARGET dcalnet::linkemu)
  add_library(dcalnet_svc_monitor STATIC monitor_service.cpp)
  target_link_libraries(dcalnet_svc_monitor
    PUBLIC dcalnet::svc_monitor_core dcalnet::svc_dds PRIVATE dcalnet::warnings)
  add_executable(dcalnet_monitor_exe main.cpp)
  set_target_properties(dcalnet_monitor_exe PROPERTIES
    OUTPUT_NAME dcalnet-monitor RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_link_libraries(dcalnet_monitor_exe PRIVATE dcalnet_svc_monitor dcalnet::warnings)
endif()
