// dcalnet — the command line: `dcalnet <subcommand> --help` for each.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <string>

#include "subcommand.hpp"

namespace {

using Registrar = void (*)(CLI::App&, dcalnet::cli::Registry&);
// One entry per subcommand file; a new subcommand (e.g. `launch`) adds its line here.
constexpr Registrar kRegistrars[] = {
    dcalnet::cli::register_sim,
    dcalnet::cli::register_reproduce,
    dcalnet::cli::register_hosts,
#if DCALNET_HAVE_LAUNCH
    dcalnet::cli::register_launch,  // launch.cpp (needs the DDS build)
#endif
#if DCALNET_HAVE_MONITORING_TOOLS  // watch_cmd.cpp … node_cmd.cpp (need the DDS topic table)
    dcalnet::cli::register_watch, dcalnet::cli::register_record, dcalnet::cli::register_replay,
    dcalnet::cli::register_export, dcalnet::cli::register_topic, dcalnet::cli::register_node,
#endif
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dcalnet: adaptive control of a direct-drive SCARA (Sadegh & Horowitz 1990), "
               "in-process and over DDS"};
  app.require_subcommand(1);
  std::string level = "info";
  app.add_option("--log-level", level, "trace, debug, info, warn, error, critical or off")
      ->capture_default_str();
  dcalnet::cli::Registry reg;
  for (Registrar r : kRegistrars) r(app, reg);

  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(level));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  for (const auto& r : reg) {
    if (r.app->parsed()) {
      try {
        return r.action();
      } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        return 1;
      }
    }
  }
  return 2;
}
