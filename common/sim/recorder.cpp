#include "sim/recorder.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace dcalnet::sim {

namespace {

constexpr std::size_t kBufBytes = 1 << 20;  // flushed when less than a row's worth is left
constexpr std::size_t kRowSlack = 1024;

std::size_t put(std::vector<char>& buf, std::size_t len, double v, char sep) {
  // std::to_chars(general, 17) is printf("%.17g"): every double round-trips.
  auto r = std::to_chars(buf.data() + len, buf.data() + buf.size() - 1, v,
                         std::chars_format::general, 17);
  len = static_cast<std::size_t>(r.ptr - buf.data());
  buf[len++] = sep;
  return len;
}

nlohmann::json vec_json(const auto& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

std::filesystem::path partial(const std::filesystem::path& p) {
  return p.parent_path() / (p.filename().string() + ".partial");
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = partial(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("write failed: " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp.string() + ": " + ec.message());
}

Recorder::Recorder(RecorderConfig cfg)
    : cfg_(std::move(cfg)),
      n_(cfg_.arm ? cfg_.arm->dof() : 0),
      r_(cfg_.arm ? cfg_.arm->param_count() : 0),
      record_every_(cfg_.scenario.record_every()),
      trace_every_(std::max(1, static_cast<int>(std::lround(cfg_.trace_period /
                                                            cfg_.scenario.control_period)))),
      inertia_(cfg_.arm ? analysis::inertia_bounds(
                              *cfg_.arm, {cfg_.arm->theta(0.0),
                                          cfg_.arm->theta(std::max(0.0, cfg_.scenario.payload.mass))})
                        : analysis::InertiaBounds{}),
      metrics_(n_ > 0 ? n_ : 1, r_ > 0 ? r_ : 1, cfg_.last_window, cfg_.scenario.control_period,
               cfg_.bound),
      lyap_(cfg_.arm, cfg_.scenario.gains, inertia_.lambda_bar()),
      pe_(n_ > 0 ? n_ : 1, r_ > 0 ? r_ : 1, cfg_.pe_window, cfg_.scenario.control_period),
      dwell_(r_ > 0 ? r_ : 1),
      drift_win_(r_ > 0 ? r_ : 1, cfg_.drift_window) {
  if (!cfg_.arm) throw std::invalid_argument("Recorder: arm model is null");
  if (n_ != scenario::kScaraJoints || r_ != scenario::kScaraParams)
    throw std::invalid_argument("Recorder: the timeseries layout is for n = 2, r = 3");
  gamma_ = analysis::gamma_decay(cfg_.scenario.gains.sigma_v, cfg_.scenario.gains.lambda_p,
                                 inertia_.lambda_M);
  if (cfg_.keep_trace) trace_.reserve(static_cast<std::size_t>(cfg_.scenario.steps() / trace_every_) + 2);
  if (cfg_.dir.empty()) return;

  std::filesystem::create_directories(cfg_.dir);
  write_file_atomic(cfg_.dir / "scenario.yaml", scenario::to_yaml(cfg_.scenario));
  ts_ = std::fopen(partial(cfg_.dir / "timeseries.csv").c_str(), "wb");
  an_ = std::fopen(partial(cfg_.dir / "analysis.csv").c_str(), "wb");
  if (!ts_ || !an_) {
    close_files(false);
    throw std::runtime_error("Recorder: cannot create CSV files in " + cfg_.dir.string());
  }
  std::fprintf(ts_, "%s\n", kTimeseriesHeader);
  std::fprintf(an_, "%s\n", kAnalysisHeader);
  ts_buf_.resize(kBufBytes);
  an_buf_.resize(kBufBytes);
}

Recorder::~Recorder() {
  if (!finished_) {
    try {
      finish(nlohmann::json::object(), false);
    } catch (...) {
      // A destructor must not throw; what could be flushed has been.
    }
  }
}

void Recorder::add(const analysis::Sample& s, const Regressor* Wd) {
  if (finished_) return;
  metrics_.add(s);
  const analysis::LyapunovValues v = lyap_(s);
  if (k_ == 0) v_first_ = v;
  v_last_ = v;
  if (Wd) pe_.add(*Wd);
  dwell_.add(s.t, s.vd, s.ad, s.theta_hat);
  drift_win_.add(s.t, s.theta_hat);

  const bool record = (k_ % record_every_) == 0;
  const bool trace = (k_ % trace_every_) == 0;
  // λ_min(G) is an r×r eigenproblem: solve it only where a value is written or traced.
  if (Wd && ((record && ts_) || trace)) {
    pe_last_ = pe_.index();
    if (!have_pe_) pe_min_ = pe_max_ = pe_last_;
    // min/max only over full windows: a half-filled window is not A.3's integral over δ.
    if (pe_.full()) {
      pe_min_ = have_pe_ ? std::min(pe_min_, pe_last_) : pe_last_;
      pe_max_ = have_pe_ ? std::max(pe_max_, pe_last_) : pe_last_;
      have_pe_ = true;
    }
  }
  if (record && ts_) write_row(s, v, pe_last_);
  if (trace && trace_.size() < trace_.capacity()) {
    TracePoint p;
    p.t = s.t;
    p.theta_hat = s.theta_hat;
    p.theta = s.theta;
    p.e_norm = s.e.norm();
    p.ev_norm = s.ev.norm();
    p.theta_err = (s.theta_hat - s.theta).norm();
    p.v = v;
    p.pe = pe_last_;
    trace_.push_back(p);
  }
  ++k_;
}

void Recorder::write_row(const analysis::Sample& s, const analysis::LyapunovValues& v, double pe) {
  std::size_t len = ts_len_;
  len = put(ts_buf_, len, s.t, ',');
  for (const Vec* x : {&s.q, &s.qd, &s.xd, &s.vd})
    for (int i = 0; i < n_; ++i) len = put(ts_buf_, len, (*x)(i), ',');
  for (int i = 0; i < r_; ++i) len = put(ts_buf_, len, s.theta_hat(i), ',');
  for (int i = 0; i < r_; ++i) len = put(ts_buf_, len, s.theta(i), ',');
  for (int i = 0; i < n_; ++i) len = put(ts_buf_, len, s.tau(i), i + 1 < n_ ? ',' : '\n');
  ts_len_ = len;

  len = an_len_;
  len = put(an_buf_, len, s.t, ',');
  len = put(an_buf_, len, s.e.norm(), ',');
  len = put(an_buf_, len, s.ev.norm(), ',');
  len = put(an_buf_, len, (s.theta_hat - s.theta).norm(), ',');
  len = put(an_buf_, len, v.v24, ',');
  len = put(an_buf_, len, v.v46, ',');
  len = put(an_buf_, len, v.v56, ',');
  len = put(an_buf_, len, v.v67, ',');
  len = put(an_buf_, len, pe, '\n');
  an_len_ = len;
  ++rows_;
  if (ts_len_ + kRowSlack > ts_buf_.size() || an_len_ + kRowSlack > an_buf_.size()) flush_buffers();
}

void Recorder::flush() {
  flush_buffers();
  for (std::FILE* f : {ts_, an_})
    if (f && std::fflush(f) != 0) io_error_ = true;
}

void Recorder::flush_buffers() {
  if (ts_ && ts_len_ && std::fwrite(ts_buf_.data(), 1, ts_len_, ts_) != ts_len_) io_error_ = true;
  if (an_ && an_len_ && std::fwrite(an_buf_.data(), 1, an_len_, an_) != an_len_) io_error_ = true;
  ts_len_ = an_len_ = 0;
}

void Recorder::close_files(bool rename) {
  flush_buffers();
  for (std::FILE** f : {&ts_, &an_}) {
    if (*f) {
      if (std::fflush(*f) != 0 || std::ferror(*f)) io_error_ = true;
      std::fclose(*f);
      *f = nullptr;
    }
  }
  if (!rename || cfg_.dir.empty()) return;
  for (const char* name : {"timeseries.csv", "analysis.csv"}) {
    std::error_code ec;
    const auto p = cfg_.dir / name;
    if (std::filesystem::exists(partial(p), ec)) std::filesystem::rename(partial(p), p, ec);
    if (ec) io_error_ = true;
  }
}

void Recorder::stop_early(double t, const std::string& reason, bool unbounded) {
  if (stopped_early_) return;
  stopped_early_ = true;
  stopped_at_ = t;
  stop_reason_ = reason;
  if (unbounded) metrics_.mark_unbounded(t, "run stopped: see stop_reason");
}

nlohmann::json Recorder::finish(const nlohmann::json& extra, bool complete) {
  if (finished_) return summary_;
  finished_ = true;
  // Keep even a partial run's rows: rename what was written (complete = false says it is partial).
  close_files(true);

  const analysis::MetricsReport m = metrics_.report();
  nlohmann::json j;
  j["law"] = cfg_.law;
  j["scenario"] = cfg_.scenario.name;
  j["scenario_file"] = cfg_.scenario.source_file;
  j["complete"] = complete && !io_error_;
  j["io_error"] = io_error_;
  j["theta_final"] = vec_json(m.theta_final);
  j["theta_true_final"] = vec_json(m.theta_true_final);
  j["theta_err_final"] = m.theta_err_final;
  j["theta_max_abs"] = m.theta_max_abs;
  j["theta_max_abs_each"] = vec_json(m.theta_max_abs_each);
  j["rms_e"] = vec_json(m.rms_e);
  j["rms_e_last4s"] = vec_json(m.rms_e_last);
  j["max_abs_e"] = vec_json(m.max_abs_e);
  j["max_abs_e_last4s"] = vec_json(m.max_abs_e_last);
  j["rms_ev"] = vec_json(m.rms_ev);
  j["rms_ev_last4s"] = vec_json(m.rms_ev_last);
  j["max_abs_ev"] = vec_json(m.max_abs_ev);
  j["max_abs_ev_last4s"] = vec_json(m.max_abs_ev_last);
  j["rms_tau"] = vec_json(m.rms_tau);
  j["rms_tau_last4s"] = vec_json(m.rms_tau_last);
  j["max_abs_tau"] = vec_json(m.max_abs_tau);
  j["last_window_s"] = m.last_window;
  j["e_final"] = vec_json(m.e_final);
  j["ev_final"] = vec_json(m.ev_final);
  j["bounded"] = m.bounded;
  j["unbounded_at"] = m.bounded ? nlohmann::json(nullptr) : nlohmann::json(m.unbounded_at);
  j["unbounded_reason"] = m.unbounded_reason ? m.unbounded_reason : "";
  j["stopped_early"] = stopped_early_;
  j["stop_reason"] = stop_reason_;
  j["stopped_at"] = stopped_early_ ? nlohmann::json(stopped_at_) : nlohmann::json(nullptr);
  j["samples"] = m.samples;
  j["steps"] = m.samples;            // callers that time the run override these two via `extra`
  j["wall_s"] = nlohmann::json(nullptr);
  j["rows"] = rows_;
  j["t_first"] = m.t_first;
  j["t_last"] = m.t_last;
  j["record_period"] = cfg_.scenario.record_period;
  j["control_period"] = cfg_.scenario.control_period;

  nlohmann::json dw = nlohmann::json::array();
  for (const auto& d : dwell_.dwells())
    dw.push_back({{"t_start", d.t_start}, {"t_end", d.t_end}, {"drift", d.drift},
                  {"max_excursion", d.max_excursion}, {"open", d.open}});
  j["dwell_drift"] = {{"count", dwell_.count()}, {"max", dwell_.max_drift()}, {"dwells", dw}};
  j["drift_last_window"] = {{"window_s", drift_win_.span()},
                            {"change", drift_win_.change()},
                            {"rate_per_s", drift_win_.rate()}};
  j["pe_index"] = {{"window_s", cfg_.pe_window},
                   {"final", pe_last_},
                   {"min_full_window", have_pe_ ? nlohmann::json(pe_min_) : nlohmann::json(nullptr)},
                   {"max_full_window", have_pe_ ? nlohmann::json(pe_max_) : nlohmann::json(nullptr)}};
  auto lv = [](const analysis::LyapunovValues& v) {
    return nlohmann::json{{"V24", v.v24}, {"V46", v.v46}, {"V56", v.v56}, {"V67", v.v67}};
  };
  j["lyapunov"] = {{"initial", lv(v_first_)}, {"final", lv(v_last_)}};
  j["lambda_m"] = inertia_.lambda_m;
  j["lambda_M"] = inertia_.lambda_M;
  j["lambda_bar"] = inertia_.lambda_bar();
  j["gamma"] = gamma_;
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  summary_ = j;
  if (!cfg_.dir.empty()) write_file_atomic(cfg_.dir / "summary.json", j.dump(2) + "\n");
  return summary_;
}

}  // namespace dcalnet::sim
