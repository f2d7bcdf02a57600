# dcalnet::config — the strict configuration layer every file format is declared with (pure: yaml-cpp
# and Eigen only, so it builds with DCALNET_BUILD_DDS=OFF and under the sanitizers).
add_library(dcalnet_config STATIC config.cpp)
add_library(dcalnet::config ALIAS dcalnet_config)
target_link_libraries(dcalnet_config PUBLIC yaml-cpp Eigen3::Eigen)
target_include_directories(dcalnet_config PUBLIC ${PROJECT_SOURCE_DIR}/common)
dcalnet_set_warnings(dcalnet_config)
