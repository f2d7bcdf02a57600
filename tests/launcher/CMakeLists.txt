# The launcher's process supervision (label `unit`: dummy children only, no DDS).
add_executable(test_launcher_supervisor test_supervisor.cpp)
target_link_libraries(test_launcher_supervisor PRIVATE dcalnet::launcher_proc GTest::gtest GTest::gtest_main)
dcalnet_set_warnings(test_launcher_supervisor)
include(GoogleTest)
gtest_discover_tests(test_launcher_supervisor PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
