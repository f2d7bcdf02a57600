// dcalnet sim: one scenario with one law, in process, into a run folder.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <string>

#include "figures.hpp"
#include "study.hpp"
#include "subcommand.hpp"

namespace dcalnet::cli {

namespace {
struct SimArgs {
  std::string scenario_file;
  std::string law = "dcal";
  std::string out;
  double duration = 0.0;
  bool no_figures = false;
};

int run_sim(const SimArgs& a) {
  scenario::Scenario s = scenario::load_scenario(a.scenario_file);
  if (a.duration > 0.0) {
    s.duration = a.duration;
    scenario::validate(s);
  }
  const control::LawKind law = parse_law(a.law);
  const std::filesystem::path out =
      a.out.empty() ? std::filesystem::path("runs") / (s.name + "-" + std::string(control::to_string(law)))
                    : std::filesystem::path(a.out);
  const std::string label = s.name + "/" + std::string(control::to_string(law));
  auto results = run_many({StudyRun{label, s, law, out}}, 1);
  const auto& r = results.front();
  if (!a.no_figures) {
    const auto f = draw_run_figures(out, out, "fig_", s.name + ", " + std::string(control::to_string(law)));
    if (!f.theta.empty()) spdlog::info("figures: {}, {}, {}", f.position.string(), f.velocity.string(), f.theta.string());
  }
  spdlog::info("run folder: {} (timeseries.csv, analysis.csv, summary.json, scenario.yaml)", out.string());
  return r.bounded ? 0 : 3;
}
}  // namespace

void register_sim(CLI::App& root, Registry& reg) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* sub = root.add_subcommand("sim", "Run one scenario with one law in process and write a run folder");
  sub->add_option("--scenario,-s", args->scenario_file, "scenario YAML (e.g. deploy/scenarios/case2.yaml)")->required();
  sub->add_option("--law,-l", args->law, "ecal, dcal, eccl or dccl")->capture_default_str();
  sub->add_option("--out,-o", args->out, "run folder (default runs/<scenario>-<law>)");
  sub->add_option("--duration", args->duration, "override timing.duration [s]");
  sub->add_flag("--no-figures", args->no_figures, "do not draw the PNG figures");
  sub->footer("Exit code 0 when the run stayed bounded, 3 when it diverged, 1 on bad input.");
  reg.push_back({sub, [args] { return run_sim(*args); }});
}

}  // namespace dcalnet::cli
