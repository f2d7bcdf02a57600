# The launcher's process supervision (label `unit`: dummy children only, no DDS).
add_executable(test_launcher_supervisor test_supervisor.cpp)
target_link_libraries(test_launcher_supervisor PRIVATE dcalnet::launcher_proc GTest::gtest GTest::gtest_main)
dcalnet_set_warnings(test_launcher_supervisor)
include(GoogleTest)
gtest_discover_tests(test_launcher_supervisor PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The service kit's pure parts (Outbox, realtime knobs): no DDS library, no socket.
add_executable(test_service_kit test_service_kit.cpp)
target_include_directories(test_service_kit PRIVATE ${PROJECT_SOURCE_DIR}/services ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(test_service_kit PRIVATE dcalnet::svc dcalnet::core GTest::gtest GTest::gtest_main)
dcalnet_set_warnings(test_service_kit)
gtest_discover_tests(test_service_kit PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
