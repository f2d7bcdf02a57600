add_executable(bench_run bench_run.cpp)
target_link_libraries(bench_run PRIVATE dcalnet::sim dcalnet::scenario benchmark::benchmark
  dcalnet::warnings)
target_compile_definitions(bench_run PRIVATE DCALNET_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")

# The machine's own wake-up jitter at 1 kHz, with and without the realtime knobs (run_loop.sh).
add_executable(bench_wakeup bench_wakeup.cpp)
dcalnet_set_warnings(bench_wakeup)

# A late-joining controller's table, on every pair of vendors (run_loop.sh).
if(DCALNET_BUILD_DDS AND TARGET dcalnet::dds)
  add_executable(bench_table_join bench_table_join.cpp)
  target_link_libraries(bench_table_join PRIVATE dcalnet::dds dcalnet::loop dcalnet::scenario)
  target_compile_definitions(bench_table_join PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dcalnet_set_warnings(bench_table_join)
endif()
