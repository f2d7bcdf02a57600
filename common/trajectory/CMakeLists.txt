add_library(dcalnet_trajectory trajectory.cpp)
add_library(dcalnet::trajectory ALIAS dcalnet_trajectory)
target_link_libraries(dcalnet_trajectory PUBLIC dcalnet::core dcalnet::model)
dcalnet_set_warnings(dcalnet_trajectory)
