# Pure tests of dcalnet::loop, the services' cores (label `unit`: no DDS, also run under ASan+UBSan).
add_executable(test_loop
  test_table_transfer.cpp
  test_table_stream.cpp
  test_controller_core.cpp
  test_plant_core.cpp
  test_monitor_core.cpp
  test_telemetry_core.cpp
  ${PROJECT_SOURCE_DIR}/tests/core/malloc_counter.cpp)
target_include_directories(test_loop PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(test_loop PRIVATE
  dcalnet::loop dcalnet::sim dcalnet::scenario GTest::gtest GTest::gtest_main)
# Counts every malloc of statically linked code, so a test can assert the 1 kHz paths allocate nothing.
target_link_options(test_loop PRIVATE -Wl,--wrap=malloc)
dcalnet_set_warnings(test_loop)
include(GoogleTest)
gtest_discover_tests(test_loop PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
