add_executable(bench_run bench_run.cpp)
target_link_libraries(bench_run PRIVATE dcalnet::sim dcalnet::scenario benchmark::benchmark
  dcalnet::warnings)
target_compile_definitions(bench_run PRIVATE DCALNET_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
