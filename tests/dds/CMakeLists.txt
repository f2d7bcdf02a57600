# DDS adapter and message tests.
#   test_msg          (label unit) the generated message code without DDS: JSON round trips of
#                     every type's probe samples, strict from_json errors, schemas, type registry,
#                     topic table, table-chunk hook. Builds with DCALNET_BUILD_DDS=OFF.
#   idlgen_errors     (label unit) the generator refuses what is outside the IDL subset, naming
#                     file:line (test_idlgen.py)
#   msg_schemas       (label unit) every probe sample's JSON validates against its JSON Schema
#                     (python3 jsonschema; skipped if that module is missing)
#   test_dds_config   (label unit) loaders, backend switch, wire helpers — opens no participant
#   dds_probe         deterministic publisher/subscriber of every topic type (a separate process)
#   test_dds          (label dds) the contract suite on every driver (test_contract.cpp),
#                     cross-process round trips of every type in all four vendor directions, the
#                     60 000-row late-joiner table, QoS read-back, incompatible QoS, status events.
#                     Each test has its own DDS domain id (listed per file), so they may run in
#                     parallel; run them under the loopback guard (docs/DDS.md).
include(GoogleTest)
include(${PROJECT_SOURCE_DIR}/cmake/DcalnetIdlgen.cmake)

# Probe samples: generated for every type from the IDL, hand-written for the hooked table chunk.
set(_probe_gen ${CMAKE_CURRENT_BINARY_DIR}/gen/probe_samples_gen.cpp)
dcalnet_idlgen(EMIT probe OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen OUTPUTS ${_probe_gen})
add_library(dcalnet_dds_probe_samples STATIC ${_probe_gen} probe_support.cpp probe_table.cpp)
target_include_directories(dcalnet_dds_probe_samples PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dcalnet_dds_probe_samples PUBLIC dcalnet::msg)
dcalnet_set_warnings(dcalnet_dds_probe_samples)

add_executable(test_msg test_msg.cpp)
target_link_libraries(test_msg PRIVATE dcalnet_dds_probe_samples GTest::gtest GTest::gtest_main)
dcalnet_set_warnings(test_msg)
gtest_discover_tests(test_msg PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_test(NAME idlgen_errors COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_idlgen.py
         ${PROJECT_SOURCE_DIR}/idl/codegen/dcalnet_idlgen.py ${PROJECT_SOURCE_DIR}/idl/dcalnet.idl)
set_tests_properties(idlgen_errors PROPERTIES LABELS unit)

add_executable(msg_json_dump msg_json_dump.cpp)
target_link_libraries(msg_json_dump PRIVATE dcalnet_dds_probe_samples)
dcalnet_set_warnings(msg_json_dump)
add_test(NAME msg_schemas COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_schemas.py
         $<TARGET_FILE:msg_json_dump>)
set_tests_properties(msg_schemas PROPERTIES LABELS unit SKIP_RETURN_CODE 77)

if(NOT TARGET dcalnet_dds_api)
  return()  # DCALNET_BUILD_DDS=OFF
endif()

add_executable(test_dds_config test_dds_config.cpp)
target_link_libraries(test_dds_config PRIVATE dcalnet_dds_api GTest::gtest GTest::gtest_main)
target_compile_definitions(test_dds_config PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dcalnet_set_warnings(test_dds_config)
gtest_discover_tests(test_dds_config PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(dds_probe dds_probe.cpp)
target_link_libraries(dds_probe PRIVATE dcalnet::dds dcalnet_dds_probe_samples CLI11::CLI11)
dcalnet_set_warnings(dds_probe)

add_executable(test_dds test_contract.cpp test_dds_roundtrip.cpp test_dds_table.cpp test_dds_qos.cpp
                        test_write_batch.cpp)
target_link_libraries(test_dds PRIVATE dcalnet::dds dcalnet_dds_probe_samples GTest::gtest GTest::gtest_main)
target_compile_definitions(test_dds PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            DCALNET_DDS_PROBE="$<TARGET_FILE:dds_probe>")
add_dependencies(test_dds dds_probe)
dcalnet_set_warnings(test_dds)
# 120 s per test: the slowest (the 60 000-row table) takes a few seconds; the probes give up
# after 30-60 s and report, so a hang shows as a failure with logs, not as a ctest kill.
gtest_discover_tests(test_dds PROPERTIES LABELS dds TIMEOUT 120 DISCOVERY_TIMEOUT 60)
