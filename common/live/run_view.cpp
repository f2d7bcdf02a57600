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

void RunView::new_run_if_restarted(double t) {
  // Plant time going back by more than a second means a new run (a watcher outlives runs).
  if (latest_t_ > 1.0 && t < latest_t_ - 1.0) {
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
    latest_t_ = t;
    ++runs_;
    touch();
  }
  latest_t_ = std::max(latest_t_, t);
}

void RunView::on_sample(const std::string& topic, const json& m, double wall_s) {
  ++samples_[topic];
  try {
    if (topic == "dcalnet/joint_state") on_state(m);
    else if (topic == "dcalnet/dcal_table") on_table(m);
    else if (topic == "dcalnet/torque_command") on_command(m, false);
    else if (topic == "dcalnet/applied_torque") on_command(m, true);
    else if (topic == "dcalnet/param_estimate") {
      const double t = num(m, "t");
      new_run_if_restarted(t);
      const auto th = vec(m, "theta_hat");
      for (std::size_t i = 0; i < th.size(); ++i) store_.add(s(idx("theta_hat", i), "theta", idx("Θ̂", i), ""), t, th[i]);
      last_["theta_hat"] = th;
      last_["theta_hat_t"] = t;
      last_["law"] = str(m, "law", "");
    } else if (topic == "dcalnet/plant_truth") {
      const double t = num(m, "t");
      new_run_if_restarted(t);
      const auto th = vec(m, "theta");
      for (std::size_t i = 0; i < th.size(); ++i) store_.add(s(idx("theta", i), "theta", idx("Θ", i), ""), t, th[i]);
      store_.add(s("payload", "payload", "m_L", "kg"), t, num(m, "payload_mass"));
      last_["theta"] = th;
    } else if (topic == "dcalnet/adaptation_status") {
      const double t = num(m, "t");
      new_run_if_restarted(t);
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

void RunView::on_state(const json& m) {
  const std::uint64_t seq = u64(m, "seq");
  const double t = num(m, "plant_time");
  new_run_if_restarted(t);
  const auto q = vec(m, "q"), qd = vec(m, "qd");
  states_[seq % states_.size()] = {seq, t, m.value("send_stamp_ns", std::int64_t{0})};
  for (std::size_t i = 0; i < q.size(); ++i) store_.add(s(idx("q", i), "q", idx("q", i), "rad"), t, q[i]);
  last_["t"] = t;
  last_["q"] = q;
  last_["stamp_ns"] = states_[seq % states_.size()].stamp_ns;  // the plant's write time (sample-to-screen delay)
  if (row_period_ > 0.0 && n_ == q.size() && qd.size() == q.size()) {
    const auto row = static_cast<std::size_t>(std::llround(t / row_period_));
    if (row < have_row_.size() && have_row_[row]) {
      std::vector<double> e(n_), ev(n_);
      for (std::size_t i = 0; i < n_; ++i) {
        const double xd = xd_[row * n_ + i], vd = vd_[row * n_ + i];
        store_.add(s(idx("q_d", i), "q", idx("q_d", i), "rad"), t, xd);
        e[i] = q[i] - xd;
        ev[i] = qd[i] - vd;
        store_.add(s(idx("e", i), "e", idx("e", i), "rad"), t, e[i]);
        store_.add(s(idx("ev", i), "ev", idx("e_v", i), "rad/s"), t, ev[i]);
      }
      last_["e"] = e;
    }
  }
}

void RunView::on_command(const json& m, bool applied) {
  const std::uint64_t key = applied ? u64(m, "seq") : u64(m, "state_seq");
  const auto tau = vec(m, "tau");
  const StateStamp& st = states_[key % states_.size()];
  if (st.seq != key) return;  // its state was not seen (yet): no time to put it at
  for (std::size_t i = 0; i < tau.size(); ++i) {
    if (applied) store_.add(s(idx("tau", i), "tau", idx("τ", i, " applied"), "N·m"), st.t, tau[i]);
    else store_.add(s(idx("tau_cmd", i), "tau", idx("τ", i, " commanded"), "N·m"), st.t, tau[i]);
  }
  if (!applied && st.stamp_ns != 0) {
    const std::int64_t stamp = m.value("send_stamp_ns", std::int64_t{0});
    if (stamp != 0) {
      const double us = static_cast<double>(stamp - st.stamp_ns) * 1e-3;
      store_.add(s("latency_us", "latency", "state→command", "µs"), st.t, us);
      latency_recent_.push(us);
      hist_.add(us);
      ++latency_n_;
      latency_max_ = std::max(latency_max_, us);
    }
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
  json mal = json::object();
  for (const auto& [k, v] : malformed_) mal[k] = v;
  json counts = json::object();
  for (const auto& [k, v] : samples_) counts[k] = v;
  return {{"experiment", experiment_},
          {"services", services_},
          {"links", links_},
          {"alarms", {{"mask", alarms_}, {"text", alarm_text_}, {"log", alarm_log_}}},
          {"latency", lat},
          {"last", last_},
          {"t", latest_t_},
          {"samples", counts},
          {"malformed", mal},
          {"memory_bytes", store_.memory_bytes()}};
}

}  // namespace dcalnet::live
