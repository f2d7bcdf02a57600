add_library(dcalnet_sim STATIC recorder.cpp runner.cpp)
add_library(dcalnet::sim ALIAS dcalnet_sim)
target_link_libraries(dcalnet_sim
  PUBLIC dcalnet::core dcalnet::model dcalnet::trajectory dcalnet::control dcalnet::plant
         dcalnet::analysis dcalnet::scenario nlohmann_json::nlohmann_json
  PRIVATE dcalnet::warnings)
