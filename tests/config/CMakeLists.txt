# The configuration layer (label `unit`: pure, also under ASan+UBSan), and the freshness of
# docs/CONFIG.md against the schemas that generate it.
include(GoogleTest)
add_executable(test_config test_config.cpp test_config_docs.cpp)
target_link_libraries(test_config PRIVATE dcalnet::config dcalnet_config_kinds GTest::gtest GTest::gtest_main)
target_compile_definitions(test_config PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dcalnet_set_warnings(test_config)
gtest_discover_tests(test_config PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The command line, through the built binaries (no DDS participant is opened).
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE dcalnet::core GTest::gtest GTest::gtest_main)
target_compile_definitions(test_cli PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DCALNET_CLI="$<TARGET_FILE:dcalnet>" DCALNET_VERSION="${PROJECT_VERSION}")
if(TARGET dcalnet_planner_exe)
  target_compile_definitions(test_cli PRIVATE DCALNET_SERVICE="$<TARGET_FILE:dcalnet_planner_exe>")
  add_dependencies(test_cli dcalnet_planner_exe)
endif()
add_dependencies(test_cli dcalnet)
dcalnet_set_warnings(test_cli)
gtest_discover_tests(test_cli PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
