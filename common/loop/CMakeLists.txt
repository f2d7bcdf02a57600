# dcalnet::loop — the distributed loop's logic without DDS: what each service does with the
# messages it receives (controller, plant/hardware side, planner's table chunks, monitor's
# run record, telemetry summary) and the experiment's emulated links. The services move
# messages in and out of these classes; `dcalnet sim --experiment` and the tests drive them
# directly.
add_library(dcalnet_loop STATIC
  controller_core.cpp plant_core.cpp monitor_core.cpp planner_core.cpp telemetry_core.cpp
  table_transfer.cpp table_stream.cpp links.cpp)
add_library(dcalnet::loop ALIAS dcalnet_loop)
target_include_directories(dcalnet_loop PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dcalnet_loop
  PUBLIC dcalnet::core dcalnet::model dcalnet::control dcalnet::trajectory dcalnet::plant
         dcalnet::analysis dcalnet::scenario dcalnet::sim dcalnet::experiment dcalnet::linkemu
         nlohmann_json::nlohmann_json spdlog::spdlog
  PRIVATE dcalnet::warnings)
