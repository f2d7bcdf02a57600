# `dcalnet`: the CLI. One .cpp per subcommand (sim, reproduce, later launch), registered in main.cpp.
add_library(dcalnet_cli_support STATIC figures.cpp report.cpp study.cpp)
# (report.cpp judges the claims of paper/NOTES.md on the runs of `reproduce`)
target_link_libraries(dcalnet_cli_support PUBLIC dcalnet::sim spdlog::spdlog PRIVATE dcalnet::warnings)
target_include_directories(dcalnet_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(dcalnet main.cpp sim_cmd.cpp reproduce_cmd.cpp hosts_cmd.cpp study_cmd.cpp study_report.cpp)
target_link_libraries(dcalnet PRIVATE dcalnet_cli_support dcalnet::sim dcalnet::hosts dcalnet::loop dcalnet::study
  CLI11::CLI11 spdlog::spdlog dcalnet::warnings)
add_dependencies(dcalnet dcalnet_hosts_guardian)  # `hosts up` and `launch --hosts` run it

# `dcalnet launch` (services/launcher/) exists only in DDS builds.
if(DCALNET_BUILD_DDS)
  target_sources(dcalnet PRIVATE launch.cpp)
  target_link_libraries(dcalnet PRIVATE dcalnet::launcher)
  target_compile_definitions(dcalnet PRIVATE DCALNET_HAVE_LAUNCH=1)
endif()
