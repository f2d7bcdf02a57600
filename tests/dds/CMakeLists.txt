# DDS adapter tests.
#   test_dds_config  (label unit) loaders, backend switch, wire helpers — opens no participant
#   dds_probe        deterministic publisher/subscriber of every topic type (a separate process)
#   test_dds         (label dds) cross-process round trips of every type in all four vendor
#                    directions, the 60 000-row late-joiner table, QoS read-back, incompatible QoS,
#                    status events. Each test has its own DDS domain id (100..199), so they may
#                    run in parallel; run them under shared/tools/netguard.
if(NOT TARGET dcalnet_dds_api)
  return()  # DCALNET_BUILD_DDS=OFF
endif()
include(GoogleTest)

add_executable(test_dds_config test_dds_config.cpp)
target_link_libraries(test_dds_config PRIVATE dcalnet_dds_api GTest::gtest GTest::gtest_main)
target_compile_definitions(test_dds_config PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dcalnet_set_warnings(test_dds_config)
gtest_discover_tests(test_dds_config PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_library(dcalnet_dds_probe_samples STATIC probe_samples.cpp)
target_link_libraries(dcalnet_dds_probe_samples PUBLIC dcalnet::core)
dcalnet_set_warnings(dcalnet_dds_probe_samples)

add_executable(dds_probe dds_probe.cpp)
target_link_libraries(dds_probe PRIVATE dcalnet::dds dcalnet_dds_probe_samples CLI11::CLI11)
dcalnet_set_warnings(dds_probe)

add_executable(test_dds test_dds_roundtrip.cpp test_dds_table.cpp test_dds_qos.cpp)
target_link_libraries(test_dds PRIVATE dcalnet::dds GTest::gtest GTest::gtest_main)
target_compile_definitions(test_dds PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            DCALNET_DDS_PROBE="$<TARGET_FILE:dds_probe>")
add_dependencies(test_dds dds_probe)
dcalnet_set_warnings(test_dds)
# 120 s per test: the slowest (the 60 000-row table) takes a few seconds; the probes give up
# after 30-60 s and report, so a hang shows as a failure with logs, not as a ctest kill.
gtest_discover_tests(test_dds PROPERTIES LABELS dds TIMEOUT 120 DISCOVERY_TIMEOUT 60)
