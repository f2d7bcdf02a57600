// dcalnet launch: one experiment as a distributed system (planner, controller, plant, monitor,
// telemetry as separate processes over DDS). The work is in services/launcher/; this file is the
// command line and the figures hook (the same gnuplot figures as `dcalnet sim`).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>
#include <string>

#include "core/exit_codes.hpp"
#include "figures.hpp"
#include "hosts/hosted_launch.hpp"
#include "hosts/run_hooks.hpp"
#include "launcher/launcher.hpp"
#include "subcommand.hpp"

namespace dcalnet::cli {

namespace {
struct LaunchArgs {
  std::string experiment;
  std::string out;
  std::string mode;
  std::string dds;
  std::string bin_dir;
  int control_domain = -1, telemetry_domain = -1;
  std::string service_log_level = "info";
  std::optional<double> duration;
  bool force = false;
  double stall_timeout = 60.0;
  double timeout = 0.0;
  double finish_grace = 30.0;
  bool no_figures = false;
  bool no_progress = false;
  std::string hosts;
};

int run(const LaunchArgs& a) {
  launcher::LaunchOptions o;
  o.experiment_file = a.experiment;
  o.out = a.out;
  if (!a.mode.empty()) o.mode = experiment::mode_from_string(a.mode);
  if (!a.dds.empty()) o.dds = a.dds;
  o.bin_dir = a.bin_dir;
  if (a.control_domain >= 0) o.control_domain = a.control_domain;
  if (a.telemetry_domain >= 0) o.telemetry_domain = a.telemetry_domain;
  o.service_log_level = a.service_log_level;
  o.duration_s = a.duration;
  o.force = a.force;
  o.stall_timeout_s = a.stall_timeout;
  o.timeout_s = a.timeout;
  o.finish_grace_s = a.finish_grace;
  o.progress = !a.no_progress;
  if (!a.no_figures) {
    o.figures = [](const std::filesystem::path& out, const experiment::Experiment& e) {
      const std::string title = e.scenario.name + ", " + std::string(control::to_string(e.law)) +
                                " (" + std::string(experiment::to_string(e.mode)) + ", " +
                                e.backend + ")";
      const auto f = draw_run_figures(out, out, "fig_", title);
      if (!f.theta.empty()) spdlog::info("launch: figures {}, {}, {}", f.position.filename().string(),
                                         f.velocity.filename().string(), f.theta.filename().string());
    };
  }
  // --hosts: the services run on the hosts of that file (namespaces made and removed around the
  // run, services/hosts/hosted_launch.hpp).
  std::unique_ptr<hosts::HostedLaunch> hosted;
  if (!a.hosts.empty()) {
    try {
      hosts::UpOptions up;
      up.bin_dir = a.bin_dir;
      hosted = std::make_unique<hosts::HostedLaunch>(a.hosts, up);
    } catch (const hosts::HostsError& err) {
      spdlog::error("launch: {}", err.what());
      return kExitBadInput;
    }
    hosted->install(o);
  }
  // Every launch: the experiment's fault schedule and the degraded rule (services/hosts/run_hooks.hpp).
  hosts::RunHooks hooks(hosted ? hosted->wire() : nullptr);
  hooks.install(o);
  return launcher::run_launch(o);
}
}  // namespace

void register_launch(CLI::App& root, Registry& reg) {
  auto a = std::make_shared<LaunchArgs>();
  CLI::App* sub = root.add_subcommand(
      "launch", "Run an experiment as separate processes over DDS and write a run folder");
  sub->add_option("experiment", a->experiment, "experiment YAML (e.g. deploy/experiments/case2-dcal.yaml)")
      ->required();
  sub->add_option("--out,-o", a->out, "run folder (default runs/<name>-<timestamp>)");
  sub->add_flag("--force", a->force, "replace a finished run in --out (else launch refuses to overwrite it)");
  sub->add_option("--duration", a->duration,
                  "run this many seconds of the scenario instead of its own duration (e.g. a short check)");
  sub->add_option("--mode", a->mode, "timing mode, overrides the file")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  sub->add_option("--dds", a->dds, "put every process on this backend, overrides the file")
      ->check(CLI::IsMember({"cyclone", "fastdds"}));
  sub->add_option("--control-domain", a->control_domain,
                  "DDS domain of the control loop, overrides the file (two runs at once need two)")
      ->check(CLI::Range(0, experiment::kMaxDomainId));
  sub->add_option("--telemetry-domain", a->telemetry_domain, "DDS telemetry domain, overrides the file")
      ->check(CLI::Range(0, experiment::kMaxDomainId));
  sub->add_option("--bin-dir", a->bin_dir, "where dcalnet-<service> are (default: beside dcalnet)");
  sub->add_option("--service-log-level", a->service_log_level, "--log-level of every service")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(launcher::kLogLevels), std::end(launcher::kLogLevels))))
      ->capture_default_str();
  sub->add_option("--stall-timeout", a->stall_timeout, "abort when plant time stops for this long [s]")
      ->capture_default_str();
  sub->add_option("--timeout", a->timeout, "abort after this much wall time [s] (0 = none)")
      ->capture_default_str();
  sub->add_option("--finish-grace", a->finish_grace,
                  "after the plant is done, wait at most this long for the monitor before Stop [s]")
      ->capture_default_str();
  sub->add_option("--hosts", a->hosts,
                  "run the services on the hosts of this file (deploy/hosts/netns-3.yaml: network namespaces "
                  "made and removed around the run; ssh hosts: real machines)");
  sub->add_flag("--no-figures", a->no_figures, "do not draw the PNG figures");
  sub->add_flag("--no-progress", a->no_progress, "no progress line");
  sub->footer(std::string(kExitCodeHelp) +
              " Everything is checked before any process starts (bad input: 2). The run folder gets "
              "experiment.yaml (resolved), logs/<service>.log, the monitor's timeseries.csv/summary.json/"
              "scenario.yaml/network.json, figures and launcher.json.");
  reg.push_back({sub, [a] { return run(*a); }});
}

}  // namespace dcalnet::cli
