// dcalnet export FILE.mcap --csv DIR — the run folder of a recorded run, rebuilt exactly as the
// monitor builds it: the recorded plant_truth, param_estimate, applied_torque, link_stats and
// heartbeat samples go, in recorded order, through loop::MonitorCore (the monitor service's core),
// so timeseries.csv and analysis.csv are those `dcalnet launch` wrote for the same run.
//
// The scenario, law and monitor thresholds come from the experiment file (--experiment; default:
// the one named in the recording's dcalnet.source metadata). A truncated or corrupt file is read
// up to its last valid record: the folder is written from what was read, the error is printed with
// the counts, and the exit code is 1.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "core/exit_codes.hpp"
#include "dds/json.hpp"
#include "experiment/experiment.hpp"
#include "loop/monitor_core.hpp"
#include "loop/table_transfer.hpp"
#include "mcap/mcap.hpp"
#include "subcommand.hpp"

namespace dcalnet::cli {

namespace {

struct Options {
  std::filesystem::path file, csv, experiment;
};

/// The experiment path the recorder stored, if any (a first pass over the metadata only).
std::filesystem::path recorded_experiment(const std::filesystem::path& file) {
  const mcap::ReadResult r = mcap::read_file(file, {});
  const auto it = r.metadata.find("dcalnet.source");
  if (it == r.metadata.end()) return {};
  const auto e = it->second.find("experiment");
  return e == it->second.end() ? std::filesystem::path{} : std::filesystem::path(e->second);
}

int run(const Options& o) {
  std::filesystem::path exp_file = o.experiment.empty() ? recorded_experiment(o.file) : o.experiment;
  if (exp_file.empty())
    throw std::invalid_argument(o.file.string() + ": the recording names no experiment file: pass --experiment FILE");
  const experiment::Experiment e = experiment::load_experiment(exp_file);
  loop::MonitorConfig mc;
  mc.scenario = e.scenario;
  mc.law = e.law;
  mc.out_dir = o.csv;
  mc.thresholds = e.monitor;
  std::filesystem::create_directories(o.csv);
  loop::MonitorCore core(mc);

  std::map<std::uint16_t, std::string> topic;
  std::uint64_t first_ns = 0, used = 0, bad = 0;
  bool plant_done = false;
  auto target = static_cast<std::uint64_t>(e.scenario.steps());
  double next_check = 0.0;
  mcap::ReadHandlers h;
  h.on_channel = [&](const mcap::Channel& c) { topic[c.id] = c.topic; };
  h.on_message = [&](const mcap::Message& m) {
    if (first_ns == 0) first_ns = m.log_time;
    const double wall = static_cast<double>(m.log_time - first_ns) * 1e-9;  // the recorder's clock, as the monitor's
    const std::string& t = topic[m.channel_id];
    try {
      const nlohmann::json j = nlohmann::json::parse(m.data);
      if (t == "dcalnet/plant_truth") core.on_truth(j.get<dds::PlantTruthMsg>());
      else if (t == "dcalnet/param_estimate") core.on_estimate(j.get<dds::ParamEstimateMsg>());
      else if (t == "dcalnet/applied_torque") core.on_applied(j.get<dds::TorqueCommandMsg>());
      else if (t == "dcalnet/link_stats") core.on_link_stats(j.get<dds::LinkStatsMsg>());
      else if (t == "dcalnet/heartbeat") {
        const auto hb = j.get<dds::HeartbeatMsg>();
        core.on_heartbeat(hb, wall);
        if (hb.service == "plant" && hb.state == dds::ServiceState::Stopped && hb.detail == "done") plant_done = true;
      } else if (t == "dcalnet/service_stats") {
        core.on_stats(j.get<dds::ServiceStatsMsg>());
      } else {
        return true;
      }
      ++used;
    } catch (const std::exception& ex) {
      if (++bad <= 5) spdlog::warn("{}: message {} on {} does not parse: {}", o.file.string(), m.sequence, t, ex.what());
      return true;
    }
    if (wall >= next_check) {
      next_check = wall + 0.1;
      core.check_heartbeats(wall);
    }
    core.process();
    return true;
  };
  const mcap::ReadResult r = mcap::read_file(o.file, h);
  if (const auto d = core.plant_steps_done()) target = *d;  // the plant's final counters
  core.process(true, plant_done ? target : core.horizon());
  const bool complete = r.complete() && plant_done && core.next_seq() >= target && target == static_cast<std::uint64_t>(e.scenario.steps());
  core.finish(complete, r.complete() ? (plant_done ? "" : "the recording ends before the plant finished") : "recording truncated or corrupt",
              {{"source", "export"}, {"recording", o.file.string()}, {"experiment", e.name}, {"mode", experiment::to_string(e.mode)},
               {"steps_planned", e.scenario.steps()}, {"table_id", loop::table_id_for(e.scenario)},
               {"messages_read", r.messages}, {"messages_used", used}, {"messages_unparsed", bad}});
  std::printf("%s: %s\n%s: %llu rows\n", o.file.c_str(), mcap::describe(r).c_str(), o.csv.c_str(), static_cast<unsigned long long>(core.rows()));
  if (!r.complete()) {
    spdlog::error("{}", r.error);
    return kExitFailed;
  }
  return bad > 0 ? kExitFailed : kExitCompleted;
}

}  // namespace

void register_export(CLI::App& root, Registry& reg) {
  auto* app = root.add_subcommand("export", "Rebuild a recorded run's folder (timeseries.csv, analysis.csv, summary.json) from MCAP");
  auto o = std::make_shared<Options>();
  app->add_option("file", o->file, "the recording (.mcap)")->required()->check(CLI::ExistingFile);
  app->add_option("--csv", o->csv, "the run folder to write")->required();
  app->add_option("--experiment", o->experiment, "the run's experiment file (default: the one the recording names)")
      ->check(CLI::ExistingFile);
  app->footer(kExitCodeHelp);
  reg.push_back({app, [o] { return run(*o); }});
}

}  // namespace dcalnet::cli
