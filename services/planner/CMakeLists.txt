# dcalnet-planner: the pure core (unit-tested without DDS) and, with DDS, the service.
add_library(dcalnet_svc_planner_core STATIC planner_core.cpp)
add_library(dcalnet::svc_planner_core ALIAS dcalnet_svc_planner_core)
target_include_directories(dcalnet_svc_planner_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(dcalnet_svc_planner_core
  PUBLIC dcalnet::svc dcalnet::scenario dcalnet::trajectory dcalnet::model
  PRIVATE dcalnet::warnings)

if(DCALNET_BUILD_DDS AND TARGET dcalnet::dds AND TARGET dcalnet::experiment AND TARGET dcalnet::linkemu)
  add_library(dcalnet_svc_planner STATIC planner_service.cpp)
  target_link_libraries(dcalnet_svc_planner
    PUBLIC dcalnet::svc_planner_core dcalnet::svc_dds PRIVATE dcalnet::warnings)
  add_executable(dcalnet_planner_exe main.cpp)
  set_target_properties(dcalnet_planner_exe PROPERTIES
    OUTPUT_NAME dcalnet-planner RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_link_libraries(dcalnet_planner_exe PRIVATE dcalnet_svc_planner dcalnet::warnings)
endif()
