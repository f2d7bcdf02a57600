# Fault schedules and their lockstep emulator windows; foreign samples and link statistics (label `unit`: pure, also under ASan+UBSan).
include(GoogleTest)
add_executable(test_fault_schedule test_fault_schedule.cpp test_foreign_samples.cpp)
target_link_libraries(test_fault_schedule PRIVATE dcalnet::linkemu GTest::gtest GTest::gtest_main)
dcalnet_set_warnings(test_fault_schedule)
gtest_discover_tests(test_fault_schedule PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(test_fault_runner test_fault_runner.cpp)
target_link_libraries(test_fault_runner PRIVATE dcalnet::hosts GTest::gtest GTest::gtest_main)
dcalnet_set_warnings(test_fault_runner)
gtest_discover_tests(test_fault_runner PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
