add_library(dcalnet_analysis STATIC sample.cpp metrics.cpp lyapunov.cpp excitation.cpp drift.cpp
  stability.cpp)
add_library(dcalnet::analysis ALIAS dcalnet_analysis)
target_link_libraries(dcalnet_analysis PUBLIC dcalnet::core dcalnet::model dcalnet::control
  PRIVATE dcalnet::warnings)
