# Multi-process tests of `dcalnet launch` (label `system`, run under netguard in CI, serially:
# each starts five processes on a 2-core machine, and their timing tests must not compete).
if(NOT DCALNET_BUILD_DDS)
  return()
endif()
add_executable(test_system test_system.cpp system_util.cpp)
target_link_libraries(test_system PRIVATE dcalnet::launcher dcalnet::launcher_proc dcalnet::sim dcalnet::scenario
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(test_system PRIVATE
  DCALNET_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DCALNET_TEST_RUNS_DIR="${CMAKE_BINARY_DIR}/test-runs")
dcalnet_set_warnings(test_system)
# The programs the tests run.
foreach(t dcalnet dcalnet_planner_exe dcalnet_controller_exe dcalnet_plant_exe dcalnet_monitor_exe
    dcalnet_telemetry_exe)
  if(TARGET ${t})
    add_dependencies(test_system ${t})
  endif()
endforeach()
include(GoogleTest)
# TIMEOUT per test: the longest (a lockstep case ii run) is bounded by the launcher's --timeout 240.
gtest_discover_tests(test_system PROPERTIES LABELS system RUN_SERIAL TRUE TIMEOUT 300
  DISCOVERY_TIMEOUT 60)
