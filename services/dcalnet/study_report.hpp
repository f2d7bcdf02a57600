#pragma once
// What `dcalnet study` writes: study.json, figures/ (gnuplot PNG), report.md, and the validation
// runs over DDS (a `dcalnet launch` subprocess per run).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/study.hpp"

namespace dcalnet::cli {

struct ValidationRun {
  std::string mode;    ///< "lockstep" | "realtime"
  std::string vendor;  ///< "cyclone" | "fastdds"
  std::string status = "re-run";  ///< a DDS run is never cached: always re-run
  int exit_code = -1;
  bool identical = false;       ///< lockstep: timeseries.csv equal to the in-process run's
  nlohmann::json summary;       ///< the launched run's summary.json (null if none)
  nlohmann::json loop_latency;  ///< network.json loop_latency_us (realtime)
  std::filesystem::path dir;
  /// Why this run counts as a failure of the study ("" = it does not): the launch failed (exit not
  /// 0 completed / 3 diverged / 4 degraded), wrote no summary, or a lockstep run differs.
  std::string failure;
};

/// One `validate:` point: its in-process prediction (computed here, with its timeseries.csv for the
/// bit-for-bit comparison) and its runs over DDS, or "skipped" (--no-validate).
struct ValidatePointOut {
  study::Point point;
  std::string label;
  std::string status;          ///< "re-run" | "skipped"
  nlohmann::json in_process;   ///< the in-process run's summary.json (null when skipped)
  std::filesystem::path dir;   ///< validate/<name>/
  std::vector<ValidationRun> runs;
};

struct StudyOutput {
  const study::Sweep* sweep = nullptr;
  std::filesystem::path out;
  std::vector<study::Point> points;
  std::vector<study::PointResult> results;
  std::vector<std::string> hashes, divergence;
  std::vector<study::Margin> margins;
  std::string validation_status = "none";  ///< "re-run" | "skipped" (--no-validate) | "none" (none in the sweep)
  std::vector<ValidatePointOut> validation;
  struct Figure {
    std::string caption;
    std::filesystem::path file;  ///< relative to out
  };
  std::vector<Figure> figures;
  long grid_computed = 0, grid_cached = 0, grid_shared = 0, refinement_computed = 0;
  int jobs = 1;
  double wall_s = 0.0;
};

/// Re-runs every `validate:` point (validate = true) or lists them as skipped; returns how many
/// runs failed (see ValidationRun::failure).
int run_validation(StudyOutput& o, bool validate);
void draw_study_figures(StudyOutput& o, study::Evaluator& ev);
void write_study_json(const StudyOutput& o);
void write_study_report(const StudyOutput& o);

}  // namespace dcalnet::cli
