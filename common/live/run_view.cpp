#include "live/run_view.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dcalnet::live {

using nlohmann::json;

namespace {

constexpr std::size_t kStateRing = 8192;  // states whose stamps are kept to match commands (8 s at 1 kHz)

/// Thrown by the field readers; on_sample counts it as a malformed sample of that topic.
struct Malformed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double num(const json& m, const char* key) {
  const auto it = m.find(key);
  if (it == m.end() || !it->is_number()) throw Malformed(key);
  return it->get<double>();
}
std::uint64_t u64(const json& m, const char* key) {
  const auto it = m.find(key);
  if (it == m.end() || !it->is_number_integer()) throw Malformed(key);
  return it->get<std::uint64_t>();
}
std::vector<double> vec(const json& m, const char* key) {
  const auto it = m.find(key);
  if (it == m.end() || !it->is_array()) throw Malformed(key);
  std::vector<double> v;
  v.reserve(it->size());
  for (const auto& x : *it) {
    if (!x.is_number()) throw Malformed(key);
    v.push_back(x.get<double>());
  }
  return v;
}
std::string str(const json& m, const char* key, const char* fallback = nullptr) {
  const auto it = m.find(key);
  if (it == m.end() || !it->is_string()) {
    if (fallback) return fallback;
    throw Malformed(key);
  }
  return it->get<std::string>();
}

std::string state_name(const json& v) {
  static const char* kNames[] = {"Starting", "Ready", "Running", "Stopping", "Stopped", "Failed"};
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i >= 0 && i < 6) return kNames[i];
  }
  throw Malformed("state");
}

std::string command_name(const json& v) {
  static const char* kNames[] = {"Start", "Stop", "Abort"};
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i >= 0 && i < 3) return kNames[i];
  }
  throw Malformed("command");
}

// (appends rather than operator+: GCC 12's -Wrestrict misfires on "literal" + std::string)
std::string idx(const char* base, std::size_t i, const char* suffix = "") {
  std::string r(base);
  r.append(std::to_string(i + 1));
  r.append(suffix);
  return r;
}

}  // namespace

double LatencyHistogram::edge(int i) { return 10.0 * std::pow(10.0, i / 5.0); }

void LatencyHistogram::add(double us) {
  if (!(us >= edge(0))) {
    ++counts[0];
    return;
  }
  const int b = static_cast<int>(std::floor(5.0 * std::log10(us / 10.0)));
  ++counts[static_cast<std::size_t>(std::clamp(b, 0, kBins) + 1)];
}

json LatencyHistogram::to_json() const {
  json edges = json::array();
  for (int i = 0; i <= kBins; ++i) edges.push_back(edge(i));
  return {{"edges_us", edges}, {"counts", counts}};
}

RunView::RunView(StoreOptions o) : store_(o), states_(kStateRing) {}

std::size_t RunView::s(const std::string& name, const std::string& group, const std::string& label,
                       const std::string& unit) {
  return store_.series({name, group, label, unit});
}

void RunView::new_run_if_restarted(Clock c, double t) {
  // A stream's own time going back by more than a second means a new run (a watcher outlives
  // runs). Each stream is compared with itself only: in lockstep the telemetry (estimates, truth,
  // status) lags the plant's joint_state by up to ~1 s, and a replay at full speed more. The first
  // stream to go back starts the new run; the others, still on the previous run then, join it when
  // they go back in turn (no second reset).
  double& latest = clock_t_[c];
  if (latest > 1.0 && t < latest - 1.0 && !clock_in_run_[c]) {
    clock_in_run_[c] = true;
    latest = t;
    latest_t_ = run_time();
    return;
  }
  if (latest > 1.0 && t < latest - 1.0) {
    store_.clear();
    std::fill(states_.begin(), states_.end(), StateStamp{});
    latency_recent_.clear();
    hist_ = {};
    latency_n_ = 0;
    latency_max_ = 0.0;
    alarms_ = 0;
    alarm_text_.clear();
    alarm_log_ = json::array();
    last_ = json::object();
    ids_ = {};
    saturated_steps_ = applied_steps_ = 0;
    last_q_.clear(), last_e_.clear(), last_ev_.clear(), last_theta_hat_.clear(), last_theta_.clear();
    latest_t_ = t;
    for (std::size_t k = 0; k < kClocks; ++k) clock_in_run_[k] = k == c || clock_t_[k] <= t + 1.0;
    latest = t;
    ++runs_;
    touch();
  }
  latest = std::max(latest, t);
  if (clock_in_run_[c]) latest_t_ = std::max(latest_t_, t);
}

double RunView::run_time() const {
  double t = 0.0;
  for (std::size_t k = 0; k < kClocks; ++k)
    if (clock_in_run_[k]) t = std::max(t, clock_t_[k]);
  return t;
}

void RunView::on_sample(const std::string& topic, const json& m, double wall_s) {
  // the 1 kHz topics are counted by their typed handlers (hot_), the others here
  if (topic != "dcalnet/joint_state" && topic != "dcalnet/torque_command" && topic != "dcalnet/applied_torque" &&
      topic != "dcalnet/param_estimate" && topic != "dcalnet/plant_truth")
    ++samples_[topic];
  try {
    if (topic == "dcalnet/joint_state") {
      const auto q = vec(m, "q"), qd = vec(m, "qd");
      on_joint_state(u64(m, "seq"), num(m, "plant_time"), m.value("send_stamp_ns", std::int64_t{0}), q, qd);
    } else if (topic == "dcalnet/dcal_table") {
      on_table(m);
    } else if (topic == "dcalnet/torque_command" || topic == "dcalnet/applied_torque") {
      const bool applied = topic == "dcalnet/applied_torque";
      const auto tau = vec(m, "tau");
      const std::uint64_t seq = u64(m, "seq"), state_seq = applied ? seq : u64(m, "state_seq");
      on_command(seq, state_seq, m.value("send_stamp_ns", std::int64_t{0}), tau, applied);
    } else if (topic == "dcalnet/param_estimate") {
      const auto th = vec(m, "theta_hat");
      const double t = num(m, "t");
      on_estimate(t, th, str(m, "law", ""));
    } else if (topic == "dcalnet/plant_truth") {
      const auto th = vec(m, "theta"), q = vec(m, "q"), qd = vec(m, "qd");
      const double t = num(m, "t"), payload = num(m, "payload_mass");
      if (qd.size() != q.size()) throw Malformed("qd");
      on_truth(t, th, payload, q, qd);
    } else if (topic == "dcalnet/adaptation_status") {
      const double t = num(m, "t");
      new_run_if_restarted(kStatusClock, t);
      const double v = num(m, "lyapunov_v"), te = num(m, "theta_error_norm"), pe = num(m, "pe_index"), dr = num(m, "drift");
      store_.add(s("V", "V", "V", ""), t, v);
      store_.add(s("theta_error_norm", "theta_err", "|Θ̃|", ""), t, te);
      store_.add(s("pe_index", "pe", "PE index λmin", ""), t, pe);
      store_.add(s("drift", "theta_err", "dwell drift |ΔΘ̂|", ""), t, dr);
      const auto a = static_cast<std::uint32_t>(u64(m, "alarms"));
      const std::string text = str(m, "alarm_text", "");
      if ((a & ~alarms_) != 0 || text != alarm_text_) {
        if ((a & ~alarms_) != 0) alarm_log_.push_back({{"t", t}, {"bits", a & ~alarms_}, {"text", text}});
        alarms_ |= a;
        alarm_text_ = text;
        touch();
      }
      last_["V"] = v;
      last_["theta_error_norm"] = te;
      last_["pe_index"] = pe;
    } else if (topic == "dcalnet/heartbeat") {
      const std::string svc = str(m, "service");
      json& e = services_[svc];
      const std::string st = state_name(m.at("state"));
      const std::string detail = str(m, "detail", "");
      if (!e.is_object() || e.value("state", "") != st || e.value("detail", "") != detail) touch();
      e["state"] = st;
      e["pid"] = m.value("pid", 0);
      e["t"] = m.value("t", 0.0);
      e["counter"] = m.value("counter", 0);
      e["detail"] = detail;
      e["last_seen_s"] = wall_s;
      // Counters (lost/late/rejected commands, deadline misses, ...) travel as a JSON detail.
      if (!detail.empty() && detail.front() == '{') {
        const json d = json::parse(detail, nullptr, false);
        if (d.is_object()) e["counters"] = d;
      }
    } else if (topic == "dcalnet/service_stats") {
      // the typed counters (ServiceStats): the publishing service's section, flattened one level
      // ("rejected.total"), plus its memory; shown beside the heartbeat's state
      const std::string svc = str(m, "service");
      json c = json::object();
      for (const char* section : {"controller", "plant", "planner"}) {
        const auto it = m.find(section);
        if (it == m.end() || !it->is_object()) continue;
        for (const auto& [k, v] : it->items()) {
          if (v.is_object()) {
            for (const auto& [k2, v2] : v.items()) c[k + "." + k2] = v2;
          } else {
            c[k] = v;
          }
        }
      }
      for (const char* k : {"rss_kb", "rss_peak_kb"})
        if (m.contains(k)) c[k] = m[k];
      json& e = services_[svc];
      e["counters"] = std::move(c);
      e["stats_seq"] = m.value("seq", 0);
      touch();
    } else if (topic == "dcalnet/link_stats") {
      links_[str(m, "link")] = m;
      touch();
    } else if (topic == "dcalnet/experiment_control") {
      experiment_ = {{"experiment_id", m.value("experiment_id", 0)},
                     {"command", command_name(m.at("command"))},
                     {"scenario", str(m, "scenario", "")},
                     {"law", str(m, "law", "")},
                     {"seed", m.value("seed", 0)}};
      touch();
    }
  } catch (const Malformed&) {
    ++malformed_[topic];
  } catch (const json::exception&) {
    ++malformed_[topic];
  }
}

void RunView::on_table(const json& m) {
  const auto id = static_cast<std::uint32_t>(u64(m, "table_id"));
  const auto first = u64(m, "first_row"), total = u64(m, "total_rows");
  const auto n = static_cast<std::uint32_t>(u64(m, "n"));
  const double period = num(m, "row_period");
  if (n == 0 || total == 0 || total > 100'000'000 || !(period > 0.0)) throw Malformed("total_rows");
  if (id != table_id_ || total * n != xd_.size() || n != n_) {
    table_id_ = id;
    n_ = n;
    row_period_ = period;
    xd_.assign(total * n, 0.0);
    vd_.assign(total * n, 0.0);
    have_row_.assign(total, false);
  }
  // the generic JSON of a chunk: either flattened (xd, vd, …) or rows [{x_d, xd_dot, ...}]
  const auto xd = vec(m, "xd"), vd = vec(m, "vd");
  const std::size_t rows = xd.size() / n;
  if (vd.size() != xd.size() || first + rows > total) throw Malformed("xd");
  std::copy(xd.begin(), xd.end(), xd_.begin() + static_cast<std::ptrdiff_t>(first * n));
  std::copy(vd.begin(), vd.end(), vd_.begin() + static_cast<std::ptrdiff_t>(first * n));
  for (std::size_t r = 0; r < rows; ++r) have_row_[first + r] = true;
}

void RunView::set_vendor(const std::string& service, const std::string& vendor) {
  json& e = services_[service];
  if (e.value("vendor", "") != vendor) touch();
  e["vendor"] = vendor;
}

void RunView::set_torque_limit(std::vector<double> limit, double control_period) {
  torque_limit_ = std::move(limit);
  control_period_ = control_period;
  touch();
}

std::size_t RunView::cached(Ids& ids, std::size_t i, const char* name, const char* group, const char* label,
                            const char* label_suffix, const char* unit) {
  if (i >= ids.size()) ids.resize(i + 1, kNoSeries);
  if (ids[i] == kNoSeries) ids[i] = s(idx(name, i), group, idx(label, i, label_suffix), unit);
  return ids[i];
}

void RunView::on_joint_state(std::uint64_t seq, double t, std::int64_t stamp_ns, std::span<const double> q,
                             std::span<const double> qd) {
  ++hot_[0];
  new_run_if_restarted(kStateClock, t);
  states_[seq % states_.size()] = {seq, t, stamp_ns};
  for (std::size_t i = 0; i < q.size(); ++i) store_.add(cached(ids_.q, i, "q", "q", "q", "", "rad"), t, q[i]);
  last_q_.assign(q.begin(), q.end());
  last_t_ = t;
  last_stamp_ns_ = stamp_ns;  // the plant's write time (sample-to-screen delay)
  (void)qd;  // measured velocity: e_v comes from the true state (on_truth)
  if (const auto row = table_row(t, q.size()))
    for (std::size_t i = 0; i < n_; ++i) store_.add(cached(ids_.qd_des, i, "q_d", "q", "q_d", "", "rad"), t, xd_[*row * n_ + i]);
}

std::optional<std::size_t> RunView::table_row(double t, std::size_t n) const {
  if (!(row_period_ > 0.0) || n != n_) return std::nullopt;
  const auto row = static_cast<std::size_t>(std::llround(t / row_period_));
  if (row >= have_row_.size() || !have_row_[row]) return std::nullopt;
  return row;
}

void RunView::on_estimate(double t, std::span<const double> theta_hat, const std::string& law) {
  ++hot_[1];
  new_run_if_restarted(kEstimateClock, t);
  for (std::size_t i = 0; i < theta_hat.size(); ++i)
    store_.add(cached(ids_.theta_hat, i, "theta_hat", "theta", "Θ̂", "", ""), t, theta_hat[i]);
  last_theta_hat_.assign(theta_hat.begin(), theta_hat.end());
  last_theta_hat_t_ = t;
  if (law != last_law_) last_law_ = law;
}

void RunView::on_truth(double t, std::span<const double> theta, double payload_mass, std::span<const double> q,
                       std::span<const double> qd) {
  // The true (undisturbed) state: what the monitor's timeseries.csv and the paper's figures call
  // e and e_v. joint_state carries the *measured* q, q̇, which in case ii include the measurement
  // disturbances d_p, d_v (±0.5 rad, ±1 rad/s): an error from it is a band of sensor noise.
  ++hot_[2];
  new_run_if_restarted(kTruthClock, t);
  for (std::size_t i = 0; i < theta.size(); ++i) store_.add(cached(ids_.theta, i, "theta", "theta", "Θ", "", ""), t, theta[i]);
  if (ids_.payload == kNoSeries) ids_.payload = s("payload", "payload", "m_L", "kg");
  store_.add(ids_.payload, t, payload_mass);
  last_theta_.assign(theta.begin(), theta.end());
  for (std::size_t i = 0; i < q.size(); ++i) store_.add(cached(ids_.q_true, i, "q_true", "q", "q", " true", "rad"), t, q[i]);
  const auto row = table_row(t, q.size());
  if (!row || qd.size() != q.size()) return;
  last_e_.resize(n_);
  last_ev_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    last_e_[i] = q[i] - xd_[*row * n_ + i];
    last_ev_[i] = qd[i] - vd_[*row * n_ + i];
    store_.add(cached(ids_.e, i, "e", "e", "e", "", "rad"), t, last_e_[i]);
    store_.add(cached(ids_.ev, i, "ev", "ev", "e_v", "", "rad/s"), t, last_ev_[i]);
  }
}

void RunView::on_command(std::uint64_t seq, std::uint64_t state_seq, std::int64_t stamp_ns, std::span<const double> tau,
                         bool applied) {
  ++hot_[applied ? 4 : 3];
  // (counted whether or not its joint_state was seen: applied_torque is reliable with a deep
  // history, the keep-last-1 joint_state is not)
  if (applied && !torque_limit_.empty()) {
    // saturated: some |τ_i| at its limit (the plant clamps to exactly ±limit: scenario arm.torque_limit);
    // the same rule as the monitor's summary.json saturated_s (sim::Recorder), so the page equals it
    bool sat = false;
    for (std::size_t i = 0; i < tau.size() && i < torque_limit_.size(); ++i)
      sat = sat || std::abs(tau[i]) >= torque_limit_[i];
    ++applied_steps_;
    if (sat) ++saturated_steps_;
  }
  const std::uint64_t key = applied ? seq : state_seq;
  const StateStamp& st = states_[key % states_.size()];
  if (st.seq != key) return;  // its state was not seen (yet): no time to put it at
  for (std::size_t i = 0; i < tau.size(); ++i) {
    if (applied) store_.add(cached(ids_.tau, i, "tau", "tau", "τ", " applied", "N·m"), st.t, tau[i]);
    else store_.add(cached(ids_.tau_cmd, i, "tau_cmd", "tau", "τ", " commanded", "N·m"), st.t, tau[i]);
  }
  if (!applied && st.stamp_ns != 0 && stamp_ns != 0) {
    const double us = static_cast<double>(stamp_ns - st.stamp_ns) * 1e-3;
    if (ids_.latency == kNoSeries) ids_.latency = s("latency_us", "latency", "state→command", "µs");
    store_.add(ids_.latency, st.t, us);
    latency_recent_.push(us);
    hist_.add(us);
    ++latency_n_;
    latency_max_ = std::max(latency_max_, us);
  }
}

json RunView::series_json() const {
  json a = json::array();
  for (std::size_t i = 0; i < store_.size(); ++i) {
    const auto& in = store_.info(i);
    a.push_back({{"id", i}, {"name", in.name}, {"group", in.group}, {"label", in.label}, {"unit", in.unit}});
  }
  return a;
}

json RunView::state() const {
  json lat = {{"n", latency_n_}, {"max_us", latency_max_}, {"histogram", hist_.to_json()}};
  if (!latency_recent_.empty()) {
    std::vector<double> v(latency_recent_.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = latency_recent_[i];
    std::sort(v.begin(), v.end());
    auto pct = [&](double p) { return v[static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1), std::floor(p * static_cast<double>(v.size()))))]; };
    lat["window"] = v.size();
    lat["p50_us"] = pct(0.50);
    lat["p90_us"] = pct(0.90);
    lat["p99_us"] = pct(0.99);
  }
  json sat = nullptr;
  if (!torque_limit_.empty())
    sat = {{"limit", torque_limit_}, {"steps", saturated_steps_}, {"applied_steps", applied_steps_},
           {"time_s", static_cast<double>(saturated_steps_) * control_period_},
           {"fraction", applied_steps_ ? static_cast<double>(saturated_steps_) / static_cast<double>(applied_steps_) : 0.0}};
  json mal = json::object();
  for (const auto& [k, v] : malformed_) mal[k] = v;
  json counts = json::object();
  for (const auto& [k, v] : samples_) counts[k] = v;
  static const char* kHot[] = {"dcalnet/joint_state", "dcalnet/param_estimate", "dcalnet/plant_truth",
                               "dcalnet/torque_command", "dcalnet/applied_torque"};
  for (std::size_t i = 0; i < hot_.size(); ++i)
    if (hot_[i]) counts[kHot[i]] = counts.value(kHot[i], std::uint64_t{0}) + hot_[i];
  json last = last_;
  if (!last_q_.empty()) {
    last["t"] = last_t_;
    last["q"] = last_q_;
    last["stamp_ns"] = last_stamp_ns_;
  }
  if (!last_e_.empty()) last["e"] = last_e_, last["ev"] = last_ev_;
  if (!last_theta_hat_.empty()) {
    last["theta_hat"] = last_theta_hat_;
    last["theta_hat_t"] = last_theta_hat_t_;
    last["law"] = last_law_;
  }
  if (!last_theta_.empty()) last["theta"] = last_theta_;
  return {{"experiment", experiment_},
          {"services", services_},
          {"links", links_},
          {"alarms", {{"mask", alarms_}, {"text", alarm_text_}, {"log", alarm_log_}}},
          {"latency", lat},
          {"saturation", sat},
          {"last", last},
          {"t", latest_t_},
          {"runs", runs_},
          {"samples", counts},
          {"malformed", mal},
          {"memory_bytes", store_.memory_bytes()}};
}

}  // namespace dcalnet::live
