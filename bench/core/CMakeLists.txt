# Core benchmarks: ns per control step (ECAL vs DCAL) and per plant step. Printed, never asserted.
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE
  dcalnet::model dcalnet::trajectory dcalnet::control dcalnet::plant dcalnet::sim dcalnet::loop
  dcalnet::experiment benchmark::benchmark)
target_compile_definitions(bench_core PRIVATE DCALNET_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
dcalnet_set_warnings(bench_core)
