# The seeded link emulator: pure (no DDS), shared by every backend; the DDS-side wrapper is the
# header-only common/dds/link.hpp.
add_library(dcalnet_linkemu link_config.cpp link_emulator.cpp link_stats.cpp faults.cpp)
add_library(dcalnet::linkemu ALIAS dcalnet_linkemu)
target_link_libraries(dcalnet_linkemu PUBLIC dcalnet::core PRIVATE yaml-cpp)
dcalnet_set_warnings(dcalnet_linkemu)
