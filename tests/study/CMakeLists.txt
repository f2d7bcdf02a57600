# The in-process experiment runner (loop::run_lockstep, `dcalnet sim --experiment`) and the study:
#   test_study       (label `unit`: no DDS; also run under ASan+UBSan)
#   test_study_dds   (label `system`): the in-process run is byte-identical to `dcalnet launch
#                    --mode lockstep` on every vendor set-up and link preset; a study's validate:
#                    point is re-run over DDS and reported (--no-validate skips it and says so).
add_executable(test_study test_lockstep_sim.cpp test_sweep.cpp)
target_link_libraries(test_study PRIVATE dcalnet::study dcalnet::loop dcalnet::sim dcalnet::scenario dcalnet::experiment
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(test_study PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DCALNET_TEST_RUNS_DIR="${CMAKE_BINARY_DIR}/test-runs")
dcalnet_set_warnings(test_study)
include(GoogleTest)
gtest_discover_tests(test_study PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

if(DCALNET_BUILD_DDS)
  # The launch helpers of the system tests (tests/system/system_util.*) are reused as they are.
  add_executable(test_study_dds test_identity.cpp test_validate.cpp ${PROJECT_SOURCE_DIR}/tests/system/system_util.cpp)
  target_include_directories(test_study_dds PRIVATE ${PROJECT_SOURCE_DIR}/tests/system)
  target_link_libraries(test_study_dds PRIVATE dcalnet::launcher_proc dcalnet::loop dcalnet::sim
    dcalnet::scenario nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_study_dds PRIVATE
    DCALNET_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DCALNET_TEST_RUNS_DIR="${CMAKE_BINARY_DIR}/test-runs")
  dcalnet_set_warnings(test_study_dds)
  foreach(t dcalnet dcalnet_planner_exe dcalnet_controller_exe dcalnet_plant_exe dcalnet_monitor_exe)
    if(TARGET ${t})
      add_dependencies(test_study_dds ${t})
    endif()
  endforeach()
  gtest_discover_tests(test_study_dds PROPERTIES LABELS system RUN_SERIAL TRUE TIMEOUT 300
    DISCOVERY_TIMEOUT 60)
endif()
