# dcalnet-plant: the pure core (unit-tested without DDS) and, with DDS, the service.
add_library(dcalnet_svc_plant_core STATIC plant_core.cpp)
add_library(dcalnet::svc_plant_core ALIAS dcalnet_svc_plant_core)
target_include_directories(dcalnet_svc_plant_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(dcalnet_svc_plant_core
  PUBLIC dcalnet::core dcalnet::model dcalnet::plant dcalnet::scenario dcalnet::linkemu
  PRIVATE dcalnet::warnings)

if(DCALNET_BUILD_DDS AND TARGET dcalnet::dds AND TARGET dcalnet::experiment AND TARGET dcalnet::linkemu)
  add_library(dcalnet_svc_plant STATIC plant_service.cpp)
  target_link_libraries(dcalnet_svc_plant
    PUBLIC dcalnet::svc_plant_core dcalnet::svc_dds dcalnet::analysis PRIVATE dcalnet::warnings)
  add_executable(dcalnet_plant_exe main.cpp)
  set_target_properties(dcalnet_plant_exe PROPERTIES
    OUTPUT_NAME dcalnet-plant RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_link_libraries(dcalnet_plant_exe PRIVATE dcalnet_svc_plant dcalnet::warnings)
endif()
