# `dcalnet`: the CLI. One .cpp per subcommand (sim, reproduce, later launch), registered in main.cpp.
add_library(dcalnet_cli_support STATIC figures.cpp report.cpp study.cpp)
# (report.cpp judges the claims of paper/NOTES.md on the runs of `reproduce`)
target_link_libraries(dcalnet_cli_support PUBLIC dcalnet::sim spdlog::spdlog PRIVATE dcalnet::warnings)
target_include_directories(dcalnet_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(dcalnet main.cpp sim_cmd.cpp reproduce_cmd.cpp hosts_cmd.cpp)
target_link_libraries(dcalnet PRIVATE dcalnet_cli_support dcalnet::sim dcalnet::hosts CLI11::CLI11
  spdlog::spdlog dcalnet::warnings)
add_dependencies(dcalnet dcalnet_hosts_guardian)  # `hosts up` and `launch --hosts` run it

# `dcalnet launch` (services/launcher/) exists only in DDS builds.
if(DCALNET_BUILD_DDS)
  target_sources(dcalnet PRIVATE launch.cpp)
  target_link_libraries(dcalnet PRIVATE dcalnet::launcher dcalnet::hosts_launch)
  target_compile_definitions(dcalnet PRIVATE DCALNET_HAVE_LAUNCH=1)
endif()
# watch, record, replay, export, topic, node (#9): read-only tools over services/web; they need the
# typed topic table and the generic reader (dds/topics.hpp), as services/web/dds_tap does.
if(DCALNET_BUILD_DDS AND EXISTS ${PROJECT_SOURCE_DIR}/common/dds/topics.hpp)
  target_sources(dcalnet PRIVATE watch_cmd.cpp record_cmd.cpp replay_cmd.cpp export_cmd.cpp topic_cmd.cpp node_cmd.cpp)
  target_link_libraries(dcalnet PRIVATE dcalnet::tap dcalnet::recorder dcalnet::web dcalnet::loop yaml-cpp)
  target_compile_definitions(dcalnet PRIVATE DCALNET_HAVE_MONITORING_TOOLS=1)
endif()
