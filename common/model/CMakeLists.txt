add_library(dcalnet_model arm_model.cpp scara_model.cpp)
add_library(dcalnet::model ALIAS dcalnet_model)
target_link_libraries(dcalnet_model PUBLIC dcalnet::core)
dcalnet_set_warnings(dcalnet_model)
