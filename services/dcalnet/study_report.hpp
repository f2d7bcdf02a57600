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
  std::string point;   ///< label
  std::string mode;    ///< "lockstep" | "realtime"
  std::string vendor;  ///< "cyclone" | "fastdds"
  int exit_code = -1;
  bool identical = false;       ///< lockstep: timeseries.csv equal to the in-process run's
  nlohmann::json summary;       ///< the launched run's summary.json (null if none)
  nlohmann::json in_process;    ///< the in-process prediction's summary.json
  nlohmann::json loop_latency;  ///< network.json loop_latency_us (realtime)
  std::filesystem::path dir;
};

struct StudyOutput {
  const study::Sweep* sweep = nullptr;
  std::filesystem::path out;
  std::vector<study::Point> points;
  std::vector<study::PointResult> results;
  std::vector<std::string> hashes, divergence;
  std::vector<study::Margin> margins;
  std::vector<ValidationRun> validation;
  struct Figure {
    std::string caption;
    std::filesystem::path file;  ///< relative to out
  };
  std::vector<Figure> figures;
  long grid_computed = 0, grid_cached = 0, grid_shared = 0, refinement_computed = 0;
  int jobs = 1;
  double wall_s = 0.0;
};

void run_validation(StudyOutput& o, int jobs);
void draw_study_figures(StudyOutput& o, study::Evaluator& ev);
void write_study_json(const StudyOutput& o);
void write_study_report(const StudyOutput& o);

}  // namespace dcalnet::cli
