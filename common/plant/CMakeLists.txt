add_library(dcalnet_plant plant.cpp)
add_library(dcalnet::plant ALIAS dcalnet_plant)
target_link_libraries(dcalnet_plant PUBLIC dcalnet::core dcalnet::model)
dcalnet_set_warnings(dcalnet_plant)
