include(GoogleTest)
find_package(Threads REQUIRED)
add_executable(dcalnet_linkemu_tests
  test_link_config.cpp test_link_emulator.cpp test_delay_line.cpp test_link_stats.cpp
  test_impaired_reader.cpp)
target_link_libraries(dcalnet_linkemu_tests PRIVATE dcalnet::linkemu GTest::gtest_main Threads::Threads)
target_compile_definitions(dcalnet_linkemu_tests PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dcalnet_set_warnings(dcalnet_linkemu_tests)
gtest_discover_tests(dcalnet_linkemu_tests PROPERTIES LABELS unit)
