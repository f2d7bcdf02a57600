# DDS round-trip benchmark (issue 3): a plain executable, not a test.
if(NOT TARGET dcalnet::dds)
  return()
endif()
add_executable(bench_pingpong bench_pingpong.cpp)
target_link_libraries(bench_pingpong PRIVATE dcalnet::dds CLI11::CLI11)
dcalnet_set_warnings(bench_pingpong)
