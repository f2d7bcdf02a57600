#pragma once
// RunView: what the dashboard shows of one run, rebuilt from the topics' samples as JSON (field
// names as in dds/messages.hpp). Pure: the watcher feeds it from DDS, tests from hand-made JSON.
//
//   joint_state      → q_i (measured: with the scenario's measurement disturbances), q_d,i (the
//                      DCAL table row at the state's plant time), state→command latency
//   dcal_table       → the desired trajectory rows (x_d, ẋ_d) by row index
//   param_estimate   → Θ̂_i
//   plant_truth      → Θ_i(t), payload, the true q_i, and e_i = q_i − q_d,i, e_v,i = q̇_i − q̇_d,i from
//                      the true (undisturbed) state, as the monitor's timeseries.csv and the paper
//   adaptation_status→ V, |Θ̃|, PE index, drift; alarms (bitmask + text), each newly raised one logged
//   torque_command   → τ_cmd,i at the answered state's time; latency = command stamp − state stamp
//   applied_torque   → τ_i (what the plant applied)
//   heartbeat        → each service's state, pid, time, counters (detail JSON, until ServiceStats)
//   service_stats    → each service's typed counters (its section, flattened) and memory
//   (set_torque_limit) → saturated steps / time from applied_torque at the scenario's limit
//   link_stats       → per link delivered/lost/…, latency percentiles
//   experiment_control → the experiment (id, scenario, law, seed, command)
// Malformed samples (a field missing or of the wrong type) are counted per topic, never fatal.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "live/ring.hpp"
#include "live/series.hpp"

namespace dcalnet::live {

/// Log-spaced latency histogram: bin i holds [edge_i, edge_{i+1}) µs; 10 µs … 1 s, 5 bins/decade.
struct LatencyHistogram {
  static constexpr int kBins = 25;
  std::array<std::uint64_t, kBins + 2> counts{};  ///< [0]: below 10 µs, [kBins+1]: ≥ 1 s
  static double edge(int i);                      ///< edge i (i = 0 … kBins) [µs]
  void add(double us);
  nlohmann::json to_json() const;
};

class RunView {
 public:
  explicit RunView(StoreOptions o = {});

  /// One sample of `topic`; `wall_s` is the viewer's clock (for "last seen").
  void on_sample(const std::string& topic, const nlohmann::json& msg, double wall_s);

  // The 1 kHz topics, typed (the watcher's hot path: no JSON per sample); on_sample reads the
  // same fields from JSON and calls these.
  void on_joint_state(std::uint64_t seq, double plant_time, std::int64_t send_stamp_ns, std::span<const double> q,
                      std::span<const double> qd);
  /// torque_command (applied = false: keyed by state_seq) or applied_torque (keyed by its seq).
  void on_command(std::uint64_t seq, std::uint64_t state_seq, std::int64_t send_stamp_ns, std::span<const double> tau,
                  bool applied);
  void on_estimate(double t, std::span<const double> theta_hat, const std::string& law);
  /// The scenario's arm.torque_limit (empty: none) and control period: applied torques at the
  /// limit count as saturated steps (state()["saturation"]: steps, time_s, fraction).
  void set_torque_limit(std::vector<double> limit, double control_period);
  /// The DDS vendor a service's heartbeat came from ("cyclone", "fastdds", or its vendor id).
  void set_vendor(const std::string& service, const std::string& vendor);
  void on_truth(double t, std::span<const double> theta, double payload_mass, std::span<const double> q,
                std::span<const double> qd);
  /// The dashboard's state panel (services, alarms, experiment, latency, links, last values).
  nlohmann::json state() const;
  /// Incremented whenever state() would say something new.
  std::uint64_t state_version() const { return state_version_; }
  SeriesStore& store() { return store_; }
  const SeriesStore& store() const { return store_; }
  /// The newest joint_state's write stamp [ns] (the plant's clock), 0 before any.
  std::int64_t last_stamp_ns() const { return last_stamp_ns_; }
  /// Series defined so far, as the page's legend needs them.
  nlohmann::json series_json() const;
  /// Samples that could not be read, per topic.
  const std::map<std::string, std::uint64_t>& malformed() const { return malformed_; }
  std::uint64_t runs() const { return runs_; }

 private:
  /// The streams whose own time marks a new run (each is a clock of its own: in lockstep the
  /// telemetry lags the control domain by up to ~1 s, the plant's look-ahead).
  enum Clock : std::size_t { kStateClock, kEstimateClock, kTruthClock, kStatusClock, kClocks };
  void new_run_if_restarted(Clock c, double t);
  double run_time() const;  ///< the newest time of the streams on the current run
  void on_table(const nlohmann::json& m);
  static constexpr std::size_t kNoSeries = ~std::size_t{0};
  using Ids = std::vector<std::size_t>;
  /// The series id of `name`i (created on first use; no string built per sample).
  std::size_t cached(Ids& ids, std::size_t i, const char* name, const char* group, const char* label,
                     const char* label_suffix, const char* unit);
  /// The table row at plant time t for an n-joint state, if that row has arrived.
  std::optional<std::size_t> table_row(double t, std::size_t n) const;
  std::size_t s(const std::string& name, const std::string& group, const std::string& label, const std::string& unit);
  void touch() { ++state_version_; }

  SeriesStore store_;
  struct StateStamp {
    std::uint64_t seq = ~0ull;
    double t = 0.0;
    std::int64_t stamp_ns = 0;
  };
  std::vector<StateStamp> states_;  ///< by seq % size: recent states' time and send stamp
  // desired trajectory (the DCAL table): rows by index
  std::uint32_t table_id_ = 0;
  double row_period_ = 0.0;
  std::uint32_t n_ = 0;
  std::vector<double> xd_, vd_;  ///< row-major, n per row
  std::vector<bool> have_row_;
  RingBuffer<double> latency_recent_{1000};  ///< the last 1000 steps' latency [µs] (percentiles)
  LatencyHistogram hist_;
  std::uint64_t latency_n_ = 0;
  double latency_max_ = 0.0;
  nlohmann::json experiment_ = nlohmann::json::object();
  nlohmann::json services_ = nlohmann::json::object();
  nlohmann::json links_ = nlohmann::json::object();
  nlohmann::json last_ = nlohmann::json::object();
  std::uint32_t alarms_ = 0;
  std::string alarm_text_;
  nlohmann::json alarm_log_ = nlohmann::json::array();
  std::map<std::string, std::uint64_t> malformed_;
  std::map<std::string, std::uint64_t> samples_;
  std::array<std::uint64_t, 5> hot_{};  ///< joint_state, param_estimate, plant_truth, torque_command, applied_torque
  struct SeriesIds {
    Ids q, qd_des, q_true, e, ev, theta_hat, theta, tau, tau_cmd;
    std::size_t payload = kNoSeries, latency = kNoSeries;
  } ids_;
  // the newest values of the 1 kHz topics (put into state()'s "last")
  std::vector<double> last_q_, last_e_, last_ev_, last_theta_hat_, last_theta_;
  double last_t_ = 0.0, last_theta_hat_t_ = 0.0;
  std::int64_t last_stamp_ns_ = 0;
  std::string last_law_;
  std::vector<double> torque_limit_;
  double control_period_ = 0.0;
  std::uint64_t saturated_steps_ = 0, applied_steps_ = 0;
  double latest_t_ = 0.0;
  std::array<double, kClocks> clock_t_{};      // each stream's newest time
  std::array<bool, kClocks> clock_in_run_{true, true, true, true};  // false: still on the previous run
  std::uint64_t runs_ = 0, state_version_ = 0;
};

}  // namespace dcalnet::live
