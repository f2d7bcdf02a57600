# dcalnet-controller: the pure core (unit-tested without DDS) and, with DDS, the service.
add_library(dcalnet_svc_controller_core STATIC controller_core.cpp)
add_library(dcalnet::svc_controller_core ALIAS dcalnet_svc_controller_core)
target_include_directories(dcalnet_svc_controller_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(dcalnet_svc_controller_core
  PUBLIC dcalnet::core dcalnet::model dcalnet::control dcalnet::trajectory dcalnet::scenario
  PRIVATE dcalnet::warnings)

if(DCALNET_BUILD_DDS AND TARGET dcalnet::dds AND TARGET dcalnet::experiment AND TARGET dcalnet::linkemu)
  add_library(dcalnet_svc_controller STATIC controller_service.cpp)
  target_link_libraries(dcalnet_svc_controller
    PUBLIC dcalnet::svc_controller_core dcalnet::svc_dds PRIVATE dcalnet::warnings)
  add_executable(dcalnet_controller_exe main.cpp)
  set_target_properties(dcalnet_controller_exe PROPERTIES
    OUTPUT_NAME dcalnet-controller RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_link_libraries(dcalnet_controller_exe PRIVATE dcalnet_svc_controller dcalnet::warnings)
endif()
