# Hosts. test_hosts_file: pure (label `unit`, also under ASan+UBSan). test_netns: makes real
# network namespaces, veths and nftables tables (label `hosts`: needs root, runs serially under
# netguard in deploy/test.sh, removes everything it makes).
include(GoogleTest)
add_executable(test_hosts_file test_hosts_file.cpp)
target_link_libraries(test_hosts_file PRIVATE dcalnet::hosts GTest::gtest GTest::gtest_main)
target_compile_definitions(test_hosts_file PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dcalnet_set_warnings(test_hosts_file)
gtest_discover_tests(test_hosts_file PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(test_netns test_netns.cpp)
target_link_libraries(test_netns PRIVATE dcalnet::hosts GTest::gtest GTest::gtest_main)
target_compile_definitions(test_netns PRIVATE DCALNET_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
dcalnet_set_warnings(test_netns)
add_dependencies(test_netns dcalnet dcalnet_hosts_guardian)
gtest_discover_tests(test_netns PROPERTIES LABELS hosts RUN_SERIAL TRUE TIMEOUT 120 DISCOVERY_TIMEOUT 60)
