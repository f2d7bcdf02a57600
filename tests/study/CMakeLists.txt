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
  dcalnet_system_test(test_study_dds SOURCES test_identity.cpp test_validate.cpp LABEL system TIMEOUT 300 SERIAL
    LIBS dcalnet::launcher_proc dcalnet::loop dcalnet::sim dcalnet::scenario)
endif()
