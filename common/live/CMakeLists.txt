# dcalnet::live — the pure part of live monitoring: bounded ring buffers, min/max decimation, the
# series store the dashboard draws from, and RunView (topic samples as JSON → series and state).
add_library(dcalnet_live STATIC decimator.cpp series.cpp run_view.cpp seq_tracker.cpp)
add_library(dcalnet::live ALIAS dcalnet_live)
target_include_directories(dcalnet_live PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dcalnet_live PUBLIC nlohmann_json::nlohmann_json PRIVATE dcalnet::warnings)
