# Live monitoring: decimation, rings, RunView, the Foxglove encoding, endpoint parsing (label `unit`,
# no sockets but a refused bind). web_synthetic is the data source of the node/browser tests.
add_executable(test_live test_live.cpp)
target_link_libraries(test_live PRIVATE dcalnet::live dcalnet::web GTest::gtest GTest::gtest_main)
dcalnet_set_warnings(test_live)
include(GoogleTest)
gtest_discover_tests(test_live PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(web_synthetic web_synthetic.cpp)
target_link_libraries(web_synthetic PRIVATE dcalnet::web CLI11::CLI11 nlohmann_json::nlohmann_json)
dcalnet_set_warnings(web_synthetic)

# `dcalnet launch --watch --record --linger` end to end (DDS sockets: label `system`, netguard).
if(DCALNET_BUILD_DDS AND EXISTS ${PROJECT_SOURCE_DIR}/common/dds/topics.hpp)
  add_test(NAME system_launch_watch_record
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launch_watch_record.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}/deploy)
  set_tests_properties(system_launch_watch_record PROPERTIES LABELS system RUN_SERIAL TRUE TIMEOUT 240)
endif()

add_executable(test_json_text test_json_text.cpp)
target_link_libraries(test_json_text PRIVATE dcalnet::msg GTest::gtest GTest::gtest_main)
dcalnet_set_warnings(test_json_text)
gtest_discover_tests(test_json_text PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
