# Runs on namespace hosts (label `hosts`: root, serial; deploy/test.sh runs them under netguard).
#   test_hosts_system: `dcalnet launch --hosts deploy/hosts/netns-3.yaml` — the lockstep identity
#   with `dcalnet sim` on three namespace hosts per vendor set-up, and the fault system tests of an
#   experiment's `faults:` (process kill / hang / restart, a partition of the plant's host).
# Each launch makes its own namespaces and its guardian removes them on every exit path; the tests
# check that none is left.
if(DCALNET_BUILD_DDS)
  include(GoogleTest)
  add_executable(test_hosts_system test_hosts_system.cpp ${PROJECT_SOURCE_DIR}/tests/system/system_util.cpp)
  target_include_directories(test_hosts_system PRIVATE ${PROJECT_SOURCE_DIR}/tests/system)
  target_link_libraries(test_hosts_system PRIVATE dcalnet::launcher_proc dcalnet::loop dcalnet::sim
    dcalnet::scenario dcalnet::hosts nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_hosts_system PRIVATE
    DCALNET_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DCALNET_TEST_RUNS_DIR="${CMAKE_BINARY_DIR}/test-runs")
  dcalnet_set_warnings(test_hosts_system)
  foreach(t dcalnet dcalnet_hosts_guardian dcalnet_planner_exe dcalnet_controller_exe dcalnet_plant_exe
            dcalnet_monitor_exe dcalnet_telemetry_exe)
    if(TARGET ${t})
      add_dependencies(test_hosts_system ${t})
    endif()
  endforeach()
  gtest_discover_tests(test_hosts_system PROPERTIES LABELS hosts RUN_SERIAL TRUE TIMEOUT 300
    DISCOVERY_TIMEOUT 60)
endif()

# test_isolation (label system, in a private namespace): a second experiment on a running one's
# domains refuses (exit 2, naming it) or, with --isolate, takes the next free pair (issue #10 §4).
if(DCALNET_BUILD_DDS)
  add_executable(test_isolation test_isolation.cpp ${PROJECT_SOURCE_DIR}/tests/system/system_util.cpp)
  target_include_directories(test_isolation PRIVATE ${PROJECT_SOURCE_DIR}/tests/system)
  target_link_libraries(test_isolation PRIVATE dcalnet::launcher_proc dcalnet::loop dcalnet::sim
    dcalnet::scenario dcalnet::experiment nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_isolation PRIVATE
    DCALNET_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DCALNET_TEST_RUNS_DIR="${CMAKE_BINARY_DIR}/test-runs")
  dcalnet_set_warnings(test_isolation)
  foreach(t dcalnet dcalnet_planner_exe dcalnet_controller_exe dcalnet_plant_exe dcalnet_monitor_exe
            dcalnet_telemetry_exe)
    if(TARGET ${t})
      add_dependencies(test_isolation ${t})
    endif()
  endforeach()
  gtest_discover_tests(test_isolation PROPERTIES LABELS system TIMEOUT 400 DISCOVERY_TIMEOUT 60)
endif()

# test_wire_loss (label hosts: root, serial, under netguard): random wire loss of 5 % at the
# plant's host over DDS — a wire_peer writes 20 000 samples at plant-host, another reads them at
# ops-host; best-effort: the reader's loss is the switch's drop count for that flow and 5 % ± 1 %;
# reliable: wire drops, repairs and what the reader still lost. Cyclone and Fast DDS.
if(DCALNET_BUILD_DDS AND TARGET dcalnet::dds)
  add_executable(wire_peer wire_peer.cpp)
  target_link_libraries(wire_peer PRIVATE dcalnet::dds)
  dcalnet_set_warnings(wire_peer)
  add_executable(test_wire_loss test_wire_loss.cpp ${PROJECT_SOURCE_DIR}/tests/system/system_util.cpp)
  target_include_directories(test_wire_loss PRIVATE ${PROJECT_SOURCE_DIR}/tests/system)
  target_link_libraries(test_wire_loss PRIVATE dcalnet::launcher_proc dcalnet::loop dcalnet::sim dcalnet::scenario
    dcalnet::hosts nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_wire_loss PRIVATE
    DCALNET_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DCALNET_TEST_RUNS_DIR="${CMAKE_BINARY_DIR}/test-runs"
    DCALNET_WIRE_PEER="$<TARGET_FILE:wire_peer>")
  dcalnet_set_warnings(test_wire_loss)
  add_dependencies(test_wire_loss wire_peer dcalnet_hosts_guardian)
  gtest_discover_tests(test_wire_loss PROPERTIES LABELS hosts RUN_SERIAL TRUE TIMEOUT 180 DISCOVERY_TIMEOUT 60)
endif()
