# Pure tests of the services' cores (label `unit`: no DDS, also run under ASan+UBSan).
add_executable(test_services
  test_table_transfer.cpp
  test_controller_core.cpp
  test_plant_core.cpp
  test_monitor_core.cpp
  test_telemetry_core.cpp
  ${PROJECT_SOURCE_DIR}/tests/core/malloc_counter.cpp)
target_include_directories(test_services PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(test_services PRIVATE
  dcalnet::svc dcalnet::svc_planner_core dcalnet::svc_controller_core dcalnet::svc_plant_core
  dcalnet::svc_monitor_core dcalnet::svc_telemetry_core dcalnet::sim dcalnet::scenario GTest::gtest GTest::gtest_main)
# Counts every malloc of statically linked code, so a test can assert the 1 kHz paths allocate nothing.
target_link_options(test_services PRIVATE -Wl,--wrap=malloc)
dcalnet_set_warnings(test_services)
include(GoogleTest)
gtest_discover_tests(test_services PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
