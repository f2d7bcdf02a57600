#pragma once
// Recorder: turns a stream of per-step samples into a run folder.
//   timeseries.csv  t,q1,q2,qd1,qd2,xd1,xd2,vd1,vd2,theta_hat1..3,theta1..3,tau1,tau2 (true state,
//                   every record_period, %.17g)
//   analysis.csv    t,e_norm,ev_norm,theta_err_norm,V24,V46,V56,V67,pe_index (same rows)
//   summary.json    metrics of SCENARIOS.md + drift, PE and Lyapunov figures (see finish())
//   scenario.yaml   the resolved scenario
// It receives samples one by one and assumes nothing about where they come from (the in-process
// runner, or a monitor rebuilding them from DDS topics). Files are written as <name>.partial and
// renamed when complete; if the Recorder is destroyed without finish() (an error, an exception),
// it still flushes what it has and writes a summary with "complete": false.
// With an empty `dir` nothing is written: metrics and the trace are kept in memory only.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/drift.hpp"
#include "analysis/excitation.hpp"
#include "analysis/lyapunov.hpp"
#include "analysis/metrics.hpp"
#include "analysis/sample.hpp"
#include "scenario/scenario.hpp"

namespace dcalnet::sim {

/// The exact timeseries.csv header (n = 2, r = 3).
inline constexpr const char* kTimeseriesHeader =
    "t,q1,q2,qd1,qd2,xd1,xd2,vd1,vd2,theta_hat1,theta_hat2,theta_hat3,theta1,theta2,theta3,tau1,"
    "tau2";
inline constexpr const char* kAnalysisHeader =
    "t,e_norm,ev_norm,theta_err_norm,V24,V46,V56,V67,pe_index";

/// A decimated in-memory copy of the run (for reports and figures without re-reading the CSV).
struct TracePoint {
  double t = 0.0;
  ParamVec theta_hat, theta;
  double e_norm = 0.0, ev_norm = 0.0, theta_err = 0.0;
  analysis::LyapunovValues v;
  double pe = 0.0;
};

struct RecorderConfig {
  std::filesystem::path dir;  ///< run folder ("" = in memory only)
  std::string law;            ///< "eccl" | "ecal" | "dccl" | "dcal"
  scenario::Scenario scenario;
  std::shared_ptr<const model::ArmModel> arm;
  double last_window = 4.0;    ///< [s] "last 4 s" metrics
  double pe_window = 4.0;      ///< δ of (A.3) [s]: one period of the cases' move/dwell cycle
  double drift_window = 10.0;  ///< trailing window of the final Θ̂ drift rate [s]
  double trace_period = 0.01;  ///< TracePoint every … [s] (rounded to whole records)
  /// false: no in-memory trace (trace() stays empty) — for a recorder that runs for hours (the
  /// monitor), whose memory must not grow with the run; last_lyapunov()/last_pe() still hold.
  bool keep_trace = true;
  analysis::DivergenceBound bound;
};

class Recorder {
 public:
  explicit Recorder(RecorderConfig cfg);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// One sample per control period, in time order. `Wd` (the row's W_d) feeds the PE index;
  /// nullptr leaves it out. Allocates nothing (the trace is reserved for the scenario's length).
  void add(const analysis::Sample& s, const Regressor* Wd);
  /// The run stopped before its planned end (divergence, an exception, a cancel); `unbounded`
  /// marks the run bounded = false (the divergence itself is also caught by the metrics).
  void stop_early(double t, const std::string& reason, bool unbounded);

  /// Flushes and renames the CSVs, writes summary.json (with `extra` merged in, e.g. wall_s,
  /// steps) and returns it. Idempotent: later calls return the same summary.
  nlohmann::json finish(const nlohmann::json& extra, bool complete = true);

  const analysis::RunMetrics& metrics() const { return metrics_; }
  const std::vector<TracePoint>& trace() const { return trace_; }
  /// The Lyapunov values of the latest sample, and the latest PE index computed.
  const analysis::LyapunovValues& last_lyapunov() const { return v_last_; }
  double last_pe() const { return pe_last_; }
  /// Writes every row added so far to the (.partial) files and flushes them to the kernel, so a
  /// process killed afterwards loses nothing added before the call.
  void flush();
  const analysis::InertiaBounds& inertia() const { return inertia_; }
  double gamma() const { return gamma_; }
  long samples() const { return metrics_.samples(); }

 private:
  void write_row(const analysis::Sample& s, const analysis::LyapunovValues& v, double pe);
  void flush_buffers();
  void close_files(bool rename);

  RecorderConfig cfg_;
  int n_, r_;
  int record_every_, trace_every_;
  long k_ = 0, rows_ = 0;
  analysis::InertiaBounds inertia_;
  double gamma_ = 0.0;
  analysis::RunMetrics metrics_;
  analysis::Lyapunov lyap_;
  analysis::PersistentExcitation pe_;
  analysis::DwellDrift dwell_;
  analysis::DriftWindow drift_win_;
  std::vector<TracePoint> trace_;
  analysis::LyapunovValues v_first_, v_last_;
  double pe_min_ = 0.0, pe_max_ = 0.0, pe_last_ = 0.0;
  bool have_pe_ = false;
  std::FILE* ts_ = nullptr;
  std::FILE* an_ = nullptr;
  std::vector<char> ts_buf_, an_buf_;
  std::size_t ts_len_ = 0, an_len_ = 0;
  bool io_error_ = false;
  bool finished_ = false;
  bool stopped_early_ = false;
  double stopped_at_ = -1.0;
  std::string stop_reason_;
  nlohmann::json summary_;
};

/// Writes `text` to dir/name atomically (dir/name.partial, then rename).
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace dcalnet::sim
