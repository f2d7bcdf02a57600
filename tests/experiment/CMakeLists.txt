# Experiment files (label `unit`: pure, no DDS; also run under ASan+UBSan).
add_executable(test_experiment test_experiment.cpp)
target_link_libraries(test_experiment PRIVATE dcalnet::experiment GTest::gtest GTest::gtest_main)
target_compile_definitions(test_experiment PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dcalnet_set_warnings(test_experiment)
include(GoogleTest)
gtest_discover_tests(test_experiment PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
