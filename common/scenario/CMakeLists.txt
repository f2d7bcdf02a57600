add_library(dcalnet_scenario STATIC scenario.cpp)
add_library(dcalnet::scenario ALIAS dcalnet_scenario)
target_link_libraries(dcalnet_scenario
  PUBLIC dcalnet::core dcalnet::config dcalnet::model dcalnet::plant dcalnet::trajectory dcalnet::control
  PRIVATE yaml-cpp dcalnet::warnings)
