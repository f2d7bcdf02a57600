# DDS Security. test_pki: the PKI script and the pre-start checks (label `unit`: openssl, no DDS).
include(GoogleTest)
add_executable(test_pki test_pki.cpp)
target_link_libraries(test_pki PRIVATE dcalnet::hosts GTest::gtest GTest::gtest_main)
target_compile_definitions(test_pki PRIVATE DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DCALNET_TEST_PKI_DIR="${CMAKE_BINARY_DIR}/test-pki")
dcalnet_set_warnings(test_pki)
gtest_discover_tests(test_pki PROPERTIES LABELS unit TIMEOUT 300 DISCOVERY_TIMEOUT 60)
