# Pure tests of the paper's mathematics (label `unit`: no DDS, also run under ASan+UBSan).
add_executable(test_core
  test_model.cpp
  test_kdl.cpp
  test_trajectory.cpp
  test_control.cpp
  test_plant.cpp
  test_theorems.cpp
  malloc_counter.cpp)
target_link_libraries(test_core PRIVATE
  dcalnet::model dcalnet::trajectory dcalnet::control dcalnet::plant
  GTest::gtest GTest::gtest_main ${orocos_kdl_LIBRARIES})
target_include_directories(test_core SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
# Every malloc made from code linked into this executable (Eigen's temporaries included) goes
# through malloc_counter.cpp, so a test can assert that a 1 kHz step allocates nothing.
target_link_options(test_core PRIVATE -Wl,--wrap=malloc)
dcalnet_set_warnings(test_core)
include(GoogleTest)
gtest_discover_tests(test_core PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
