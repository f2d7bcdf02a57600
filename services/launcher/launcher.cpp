// The experiment runner behind `dcalnet launch` (the steps are listed in launcher.hpp).
#include "launcher/launcher.hpp"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <cctype>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <spdlog/spdlog.h>
#include <thread>

#include "dds/json.hpp"
#include "dds/participant.hpp"
#include "dds/qos.hpp"
#include "dds/transport.hpp"
#include "launcher/shm.hpp"
#include "launcher/supervisor.hpp"
#include "loop/links.hpp"

namespace dcalnet::launcher {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// ---- signals: the handler only counts; the loop decides (first: stop in order, second: kill) ----
std::atomic<int> g_signals{0};
static_assert(std::atomic<int>::is_always_lock_free);
extern "C" void on_launcher_signal(int) { g_signals.fetch_add(1, std::memory_order_relaxed); }

class SignalScope {
 public:
  SignalScope() {
    g_signals.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_launcher_signal;
    sigemptyset(&sa.sa_mask);
    for (std::size_t i = 0; i < std::size(kSignals); ++i) ::sigaction(kSignals[i], &sa, &old_[i]);
    // A closed stdout/stderr (`dcalnet launch … | head`) must not kill the supervisor mid-run:
    // a write then fails with EPIPE instead. Children get SIGPIPE back (process.cpp).
    struct sigaction ign {};
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    ::sigaction(SIGPIPE, &ign, &old_pipe_);
  }
  ~SignalScope() {
    for (std::size_t i = 0; i < std::size(kSignals); ++i) ::sigaction(kSignals[i], &old_[i], nullptr);
    ::sigaction(SIGPIPE, &old_pipe_, nullptr);
  }
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;

 private:
  static constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old_[std::size(kSignals)] {};
  struct sigaction old_pipe_ {};
};

std::string_view state_name(dds::ServiceState s) {
  switch (s) {
    case dds::ServiceState::Starting: return "Starting";
    case dds::ServiceState::Ready: return "Ready";
    case dds::ServiceState::Running: return "Running";
    case dds::ServiceState::Stopping: return "Stopping";
    case dds::ServiceState::Stopped: return "Stopped";
    case dds::ServiceState::Failed: return "Failed";
  }
  return "?";
}

/// What the heartbeats of one service said last.
struct ServiceView {
  bool seen = false;
  pid_t pid = -1;
  dds::ServiceState state = dds::ServiceState::Starting;
  double t = 0.0;
  std::string detail;
  json stats;            ///< its last ServiceStats (JSON of the typed sample), null if none yet
  std::uint64_t beats = 0;
  json realtime;         ///< scheduling and memory seen in /proc once it ran (observed_realtime)
};

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

std::string iso_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S%z", &tm);
  return buf;
}

/// A JSON file, or null if it is missing or unreadable.
json read_json_file(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  json j = json::parse(in, nullptr, false);
  return j.is_discarded() ? json(nullptr) : j;
}

/// What the kernel says about a process's scheduling and memory (the realtime knobs it achieved).
json observed_realtime(pid_t pid) {
  json j = json::object();
  const int policy = ::sched_getscheduler(pid);
  sched_param sp{};
  ::sched_getparam(pid, &sp);
  j["policy"] = policy == SCHED_FIFO ? "fifo" : policy == SCHED_RR ? "rr" : policy < 0 ? "?" : "other";
  j["priority"] = sp.sched_priority;
  std::ifstream st("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(st, line);) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon);
    std::string val = line.substr(colon + 1);
    val.erase(0, val.find_first_not_of(" \t"));
    if (key == "Cpus_allowed_list") j["cpus"] = val;
    else if (key == "VmLck") j["locked_kb"] = std::atol(val.c_str());
    else if (key == "VmRSS") j["rss_kb"] = std::atol(val.c_str());
  }
  return j;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// One launch: owns the supervisor, the launcher's DDS entities and the bookkeeping.
class Run {
 public:
  Run(const LaunchOptions& o, experiment::Experiment e, fs::path out)
      : o_(o), e_(std::move(e)), out_(std::move(out)), t0_(Clock::now()) {}

  int execute();

 private:
  enum class Outcome { Completed, Failed, Aborted, Interrupted, Diverged };

  // --- DDS ---
  void open_dds();
  void close_dds();
  void write_control(dds::ExperimentCommand c);
  void drain_dds();

  // --- processes ---
  SupervisedSpec spec_of(const experiment::ProcessSpec& p) const;
  bool spawn(const experiment::ProcessSpec& p);
  /// One supervision step: reaps, restarts, reads heartbeats; false once the run must end.
  bool step();
  /// Waits (stepping) until `done()` or the deadline; false on deadline, interrupt or failure.
  bool wait_until(const std::function<bool()>& done, double deadline_s, const char* what);
  bool ready(const std::string& name) const;
  /// Reported Stopped, or exited.
  bool done(const std::string& name) const;
  void stop_everything(bool graceful);
  void start_extra_children();
  void stop_extra_children();
  void fail(Outcome o, std::string reason);
  void note(const std::string& kind, const std::string& name, const std::string& msg);

  // --- output ---
  void progress(bool force);
  void write_launcher_json(int exit_code);

  const LaunchOptions& o_;
  experiment::Experiment e_;
  fs::path out_;
  Clock::time_point t0_;
  fs::path bin_dir_;
  std::set<std::string> shm_before_;
  std::vector<std::string> shm_removed_;

  Supervisor sup_;
  std::unique_ptr<dds::Participant> tele_, ctrl_;
  std::unique_ptr<dds::Reader<dds::HeartbeatMsg>> hb_reader_;
  std::unique_ptr<dds::Reader<dds::ServiceStatsMsg>> stats_reader_;
  std::unique_ptr<dds::Reader<dds::AdaptationStatusMsg>> status_reader_;
  std::unique_ptr<dds::Writer<dds::ExperimentControlMsg>> control_writer_;

  std::map<std::string, ServiceView> views_;
  std::set<pid_t> foreign_pids_;
  std::string last_alarm_;
  std::uint32_t alarms_ = 0;

  std::optional<Outcome> outcome_;
  std::string outcome_word_;  ///< as the outcome hook left it ("" = the launcher's own word)
  std::string reason_;
  json events_ = json::array();
  json outages_ = json::array();
  std::map<std::string, std::size_t> open_outage_;  ///< service → index in outages_

  double discovery_s_ = -1.0, start_s_ = -1.0, plant_done_s_ = -1.0;
  double last_plant_t_ = -1.0, last_plant_change_s_ = 0.0;
  Tick tick() {
    const double now = seconds_since(t0_);
    double t = last_plant_t_;
    if (t >= 0.0 && e_.mode == experiment::Mode::Realtime && !plant_done_) t += now - last_plant_change_s_;
    return Tick{t, now, sup_};
  }
  bool plant_done_ = false;
  int signals_seen_ = 0;
  double last_progress_s_ = -10.0;
  bool tty_ = false, bar_drawn_ = false;
  std::vector<std::string> killed_;
  std::vector<std::unique_ptr<Child>> extra_;  ///< LaunchOptions::extra_children
};

void Run::note(const std::string& kind, const std::string& name, const std::string& msg) {
  events_.push_back({{"t_s", seconds_since(t0_)}, {"kind", kind}, {"service", name}, {"message", msg},
                     {"plant_t", last_plant_t_}});
}

void Run::fail(Outcome o, std::string reason) {
  if (outcome_) return;  // the first cause is the one reported
  outcome_ = o;
  reason_ = std::move(reason);
  if (bar_drawn_) std::fputc('\n', stderr), bar_drawn_ = false;
  if (o == Outcome::Interrupted) spdlog::warn("launch: {}", reason_);
  else spdlog::error("launch: {}", reason_);
  note(o == Outcome::Interrupted ? "interrupted" : "abort", "", reason_);
}

void Run::open_dds() {
  const auto backend = dds::backend_from_string(e_.backend);
  if (!backend) throw std::invalid_argument("unknown backend " + e_.backend);
  const dds::TransportConfig transport = dds::load_transport(e_.transport_file);
  tele_ = dds::Participant::create(*backend, e_.telemetry_domain, transport);
  ctrl_ = dds::Participant::create(*backend, e_.control_domain, transport);
  const auto qos = [&](const auto& topic) { return dds::load_qos_profile(e_.qos_file, std::string(topic.qos_profile)); };
  hb_reader_ = tele_->create_reader(dds::topics::heartbeat, qos(dds::topics::heartbeat));
  stats_reader_ = tele_->create_reader(dds::topics::service_stats, qos(dds::topics::service_stats));
  status_reader_ = tele_->create_reader(dds::topics::adaptation_status, qos(dds::topics::adaptation_status));
  control_writer_ = ctrl_->create_writer(dds::topics::experiment_control, qos(dds::topics::experiment_control));
}

void Run::close_dds() {
  control_writer_.reset();
  status_reader_.reset();
  stats_reader_.reset();
  hb_reader_.reset();
  ctrl_.reset();
  tele_.reset();
}

void Run::write_control(dds::ExperimentCommand c) {
  if (!control_writer_) return;
  dds::ExperimentControlMsg m;
  m.experiment_id = e_.robot_id;
  m.command = c;
  m.scenario = e_.scenario.name;
  m.law = std::string(control::to_string(e_.law));
  m.seed = e_.seed;
  const char* name = c == dds::ExperimentCommand::Start  ? "Start"
                     : c == dds::ExperimentCommand::Stop ? "Stop"
                                                         : "Abort";
  if (!control_writer_->write(m)) spdlog::warn("launch: writing {} failed", name);
  note("control", "", std::string(name) + " written");
}

void Run::drain_dds() {
  dds::HeartbeatMsg hb;
  while (hb_reader_ && hb_reader_->take(hb)) {
    // Only our own children count: another experiment on the same domains must not steer this
    // one (and is worth a warning: the two runs would mix their data).
    const pid_t ours = sup_.pid(hb.service);
    if (hb.pid != ours) {
      if (foreign_pids_.insert(hb.pid).second && !sup_.records().empty()) {
        bool old_life = false;  // a previous life of one of ours (restarted) is not foreign
        for (const auto& r : sup_.records())
          for (const auto& run : r.runs) old_life = old_life || run.pid == hb.pid;
        if (!old_life && bar_drawn_) std::fputc('\n', stderr), bar_drawn_ = false;
        if (!old_life)
          spdlog::warn("launch: heartbeat of '{}' from pid {}, not one of ours: another experiment "
                       "uses domains {}/{}?", hb.service, hb.pid, e_.control_domain,
                       e_.telemetry_domain);
      }
      continue;
    }
    ServiceView& v = views_[hb.service];
    const bool changed = !v.seen || v.state != hb.state || v.pid != hb.pid;
    v.seen = true;
    v.pid = hb.pid;
    v.state = hb.state;
    v.t = hb.t;
    v.detail = hb.detail;
    ++v.beats;
    if (changed) {
      spdlog::debug("launch: {} (pid {}) {}{}", hb.service, hb.pid, state_name(hb.state),
                    hb.detail.empty() ? "" : ": " + hb.detail);
      note("heartbeat", hb.service, std::string(state_name(hb.state)) +
                                        (hb.detail.empty() ? "" : ": " + hb.detail));
      if (hb.state == dds::ServiceState::Failed && bar_drawn_) std::fputc('\n', stderr), bar_drawn_ = false;
      if (hb.state == dds::ServiceState::Failed)
        spdlog::error("launch: {} reports Failed: {}", hb.service, hb.detail);
      // Its realtime knobs are applied before Ready: what the kernel shows once it runs.
      if (hb.state == dds::ServiceState::Running) v.realtime = observed_realtime(hb.pid);
      // A restarted service that runs again closes its outage.
      if (hb.state == dds::ServiceState::Running) {
        if (auto it = open_outage_.find(hb.service); it != open_outage_.end()) {
          auto& out = outages_[it->second];
          out["resumed_wall_s"] = seconds_since(t0_);
          out["resumed_plant_t"] = last_plant_t_;
          open_outage_.erase(it);
          if (bar_drawn_) std::fputc('\n', stderr), bar_drawn_ = false;
          spdlog::info("launch: {} is running again (pid {})", hb.service, hb.pid);
        }
      }
    }
    if (hb.service == "plant") {
      if (hb.t != last_plant_t_) {
        last_plant_t_ = hb.t;
        last_plant_change_s_ = seconds_since(t0_);
      }
      if (hb.state == dds::ServiceState::Stopped && !plant_done_ && start_s_ >= 0.0) {
        plant_done_ = true;
        plant_done_s_ = seconds_since(t0_);
      }
    }
  }
  // The services' counters (launcher.json processes[].stats): our children's only.
  dds::ServiceStatsMsg ss;
  while (stats_reader_ && stats_reader_->take(ss))
    if (ss.pid == sup_.pid(ss.service) && ss.experiment_id == e_.robot_id) views_[ss.service].stats = ss;
  dds::AdaptationStatusMsg st;
  while (status_reader_ && status_reader_->take(st)) {
    alarms_ |= st.alarms;
    if (!st.alarm_text.empty() && st.alarm_text != last_alarm_) {
      if (bar_drawn_) std::fputc('\n', stderr), bar_drawn_ = false;
      spdlog::warn("launch: monitor alarm at t = {:.3f} s: {}", st.t, st.alarm_text);
      note("alarm", "monitor", st.alarm_text);
    }
    last_alarm_ = st.alarm_text;
  }
}

SupervisedSpec Run::spec_of(const experiment::ProcessSpec& p) const {
  SupervisedSpec s;
  s.spawn.name = p.name;
  s.spawn.argv = {(bin_dir_ / ("dcalnet-" + p.name)).string(),
                  "--experiment", (out_ / "experiment.yaml").string(),
                  "--dds", p.backend,
                  "--out", out_.string(),
                  "--log-level", o_.service_log_level};
  for (const auto& a : p.extra_args) s.spawn.argv.push_back(a);
  s.spawn.log_file = out_ / "logs" / (p.name + ".log");
  s.restart = p.restart;
  s.max_restarts = p.max_restarts;
  if (o_.wrap_spawn) o_.wrap_spawn(s, p);
  return s;
}

bool Run::spawn(const experiment::ProcessSpec& p) {
  try {
    const pid_t pid = sup_.start(spec_of(p));
    spdlog::info("launch: started {} (pid {}, {})", p.name, pid, p.backend);
    note("start", p.name, "pid " + std::to_string(pid));
    return true;
  } catch (const ProcessError& err) {
    fail(Outcome::Failed, err.what());
    return false;
  }
}

bool Run::ready(const std::string& name) const {
  auto it = views_.find(name);
  if (it == views_.end() || !it->second.seen) return false;
  const auto s = it->second.state;
  return s == dds::ServiceState::Ready || s == dds::ServiceState::Running;
}

bool Run::done(const std::string& name) const {
  if (!sup_.running(name)) return true;
  auto it = views_.find(name);
  return it != views_.end() && it->second.seen && it->second.state == dds::ServiceState::Stopped;
}

bool Run::step() {
  const int sig = g_signals.load(std::memory_order_relaxed);
  if (sig > signals_seen_) {
    signals_seen_ = sig;
    fail(Outcome::Interrupted, "interrupted (signal): stopping every process");
    return false;
  }
  for (const auto& ev : sup_.poll()) {
    if (bar_drawn_) std::fputc('\n', stderr), bar_drawn_ = false;
    const experiment::ProcessSpec* spec = e_.process(ev.name);
    const bool optional = ev.name == "telemetry";
    switch (ev.kind) {
      case SupervisionEvent::Kind::Exited:
        note("exit", ev.name, ev.message);
        if (ev.status.ok()) {
          spdlog::info("launch: {}", ev.message);
          if (ev.name == "plant" && start_s_ >= 0.0 && !plant_done_) {
            plant_done_ = true;
            plant_done_s_ = seconds_since(t0_);
          }
        } else if (sup_.stopping()) {
          spdlog::info("launch: {}", ev.message);
        } else {
          spdlog::error("launch: {} crashed: {} (log: {})", ev.name, ev.status.text(),
                        (out_ / "logs" / (ev.name + ".log")).string());
          if (!(spec && spec->restart)) {
            if (optional) {
              spdlog::warn("launch: {} is optional: the run goes on without it", ev.name);
            } else {
              fail(Outcome::Failed, ev.name + " failed (" + ev.status.text() + ") and has no restart policy");
            }
          }
        }
        break;
      case SupervisionEvent::Kind::Restarted: {
        spdlog::warn("launch: {} (new pid {})", ev.message, ev.new_pid);
        note("restart", ev.name, ev.message + ", new pid " + std::to_string(ev.new_pid));
        json out = {{"service", ev.name}, {"old_pid", ev.pid}, {"new_pid", ev.new_pid},
                    {"exit", ev.status.text()}, {"crash_wall_s", seconds_since(t0_)},
                    {"crash_plant_t", last_plant_t_}, {"resumed_wall_s", nullptr},
                    {"resumed_plant_t", nullptr}};
        open_outage_[ev.name] = outages_.size();
        outages_.push_back(out);
        views_[ev.name] = ServiceView{};
        break;
      }
      case SupervisionEvent::Kind::GaveUp:
      case SupervisionEvent::Kind::RestartFailed:
        note(ev.kind == SupervisionEvent::Kind::GaveUp ? "gave_up" : "restart_failed", ev.name, ev.message);
        if (optional) spdlog::warn("launch: {}", ev.message);
        else fail(Outcome::Failed, ev.message);
        break;
    }
  }
  drain_dds();
  for (const auto& [name, v] : views_)
    if (v.seen && v.state == dds::ServiceState::Failed && name != "telemetry" &&
        !(e_.process(name) && e_.process(name)->restart) && !sup_.stopping())
      fail(Outcome::Failed, name + " reported Failed: " + v.detail);
  if (outcome_) return false;
  if (o_.timeout_s > 0.0 && seconds_since(t0_) > o_.timeout_s) {
    fail(Outcome::Aborted, "timeout: " + std::to_string(o_.timeout_s) + " s of wall time");
    return false;
  }
  return true;
}

bool Run::wait_until(const std::function<bool()>& done, double deadline_s, const char* what) {
  while (true) {
    if (!step()) return false;
    if (done()) return true;
    if (seconds_since(t0_) > deadline_s) {
      std::string missing;
      for (const auto& p : e_.processes) {
        if (!p.enabled) continue;
        auto it = views_.find(p.name);
        const std::string st = it == views_.end() || !it->second.seen
                                   ? "no heartbeat"
                                   : std::string(state_name(it->second.state));
        if (!ready(p.name)) missing += (missing.empty() ? "" : ", ") + p.name + " (" + st + ")";
      }
      fail(Outcome::Aborted, std::string(what) + " timed out after " +
                                 std::to_string(e_.discovery_timeout_s) + " s; not ready: " + missing);
      return false;
    }
    progress(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void Run::progress(bool force) {
  if (!o_.progress) return;
  if (tty_ && start_s_ < 0.0) return;  // the bar starts with the run; discovery logs lines
  const double now = seconds_since(t0_);
  const double period = tty_ ? 0.2 : 1.0;
  if (!force && now - last_progress_s_ < period) return;
  last_progress_s_ = now;
  const double dur = e_.scenario.duration;
  const double t = std::max(0.0, last_plant_t_);
  const double frac = std::clamp(t / dur, 0.0, 1.0);
  std::string states;
  for (const auto& p : e_.processes) {
    if (!p.enabled) continue;
    auto it = views_.find(p.name);
    const std::string st = it == views_.end() || !it->second.seen ? (sup_.running(p.name) ? "up" : "-")
                                                                  : std::string(state_name(it->second.state));
    states += " " + p.name + ":" + st;
  }
  char head[160];
  std::snprintf(head, sizeof head, "t = %7.3f / %.3f s (%3.0f%%)  wall %6.1f s ", t, dur, 100.0 * frac, now);
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(std::lround(frac * kWidth));
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r[%s] %s%s\033[K", bar.c_str(), head, states.c_str());
    std::fflush(stderr);
    bar_drawn_ = true;
  } else {
    std::fprintf(stderr, "launch: %s%s\n", head, states.c_str());
  }
}

void Run::stop_everything(bool graceful) {
  sup_.begin_stop();
  const auto wait_exit = [&](double seconds) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (!sup_.all_exited() && Clock::now() < end) {
      sup_.poll();
      drain_dds();
      const int sig = g_signals.load(std::memory_order_relaxed);
      if (sig > signals_seen_) {  // a second Ctrl-C: no more waiting
        signals_seen_ = sig;
        spdlog::warn("launch: second interrupt: killing every process");
        note("kill", "", "second interrupt");
        sup_.kill_all();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  if (!sup_.all_exited()) {
    write_control(graceful ? dds::ExperimentCommand::Stop : dds::ExperimentCommand::Abort);
    wait_exit(o_.stop_grace_s);
  }
  if (!sup_.all_exited()) {
    spdlog::info("launch: SIGTERM to the processes still running");
    note("sigterm", "", "");
  }
  killed_ = sup_.stop_all(std::chrono::milliseconds(static_cast<long>(o_.term_grace_s * 1000)));
  for (const auto& k : killed_) {
    spdlog::error("launch: {} ignored SIGTERM for {} s: killed", k, o_.term_grace_s);
    note("sigkill", k, "did not stop within the grace period");
  }
  sup_.poll();
}

void Run::start_extra_children() {
  for (const auto& spec : o_.extra_children) {
    try {
      extra_.push_back(std::make_unique<Child>(spec));
      spdlog::info("launch: started {} (pid {})", spec.name, extra_.back()->pid());
      note("start", spec.name, "pid " + std::to_string(extra_.back()->pid()));
    } catch (const ProcessError& err) {
      spdlog::warn("launch: {} did not start: {}", spec.name, err.what());  // it accompanies the run
      note("extra_failed", spec.name, err.what());
    }
  }
}

void Run::stop_extra_children() {
  if (o_.extra_linger_s > 0.0 && *outcome_ != Outcome::Interrupted &&
      std::any_of(extra_.begin(), extra_.end(), [](const auto& c) { return c->running() && !c->poll(); })) {
    spdlog::info("launch: run over; the accompanying programs keep running {:.0f} s (--linger; Ctrl-C ends it)",
                 o_.extra_linger_s);
    const auto end = Clock::now() + std::chrono::duration<double>(o_.extra_linger_s);
    const int sig0 = g_signals.load(std::memory_order_relaxed);
    while (Clock::now() < end && g_signals.load(std::memory_order_relaxed) == sig0 &&
           std::any_of(extra_.begin(), extra_.end(), [](const auto& c) { return c->running() && !c->poll(); }))
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // SIGINT first: a recorder closes its file, a viewer finishes; then the services' graces.
  for (const auto& c : extra_)
    if (c->running()) c->signal_group(SIGINT);
  const auto step = [&](double seconds, int sig) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    for (const auto& c : extra_)
      while (c->running() && !c->poll() && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (const auto& c : extra_)
      if (c->running()) c->signal_group(sig);
  };
  step(o_.stop_grace_s, SIGTERM);
  step(o_.term_grace_s, SIGKILL);
  for (const auto& c : extra_) {
    if (c->running()) c->kill_and_reap();
    note("exit", c->name(), c->status() ? c->status()->text() : "?");
  }
}

int Run::execute() {
  tty_ = ::isatty(STDERR_FILENO) == 1;
  bin_dir_ = o_.bin_dir;  // resolved and checked by preflight()

  fs::create_directories(out_ / "logs");
  {
    std::ofstream f(out_ / "experiment.yaml");
    f << "# Resolved by `dcalnet launch` from " << e_.source_file << " on " << iso_now() << "\n"
      << experiment::to_yaml(e_);
    if (!f) {
      spdlog::error("launch: cannot write {}", (out_ / "experiment.yaml").string());
      return kExitBadInput;
    }
  }
  shm_before_ = fastdds_shm_entries();
  spdlog::info("launch: {} ({} {}, default backend {}, domains {}/{}) into {}", e_.name,
               experiment::to_string(e_.mode), control::to_string(e_.law), e_.backend,
               e_.control_domain, e_.telemetry_domain, out_.string());

  SignalScope signals;
  try {
    if (o_.before_dds) o_.before_dds();
    open_dds();
  } catch (const std::exception& err) {
    fail(Outcome::Failed, std::string("cannot open the launcher's DDS participants: ") + err.what());
  }

  const double discovery_deadline = e_.discovery_timeout_s;
  if (!outcome_) {
    // The monitor first so that it records from the first sample; it should be Ready on its own,
    // but if it waits for peers we go on after a quarter of the discovery budget.
    if (spawn(*e_.process("monitor"))) {
      const double monitor_deadline = std::min(discovery_deadline, 0.25 * discovery_deadline);
      const auto mon_ready = [&] { return ready("monitor"); };
      while (!outcome_ && !mon_ready() && seconds_since(t0_) < monitor_deadline) {
        if (!step()) break;
        progress(false);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (!outcome_ && !mon_ready())
        spdlog::warn("launch: monitor not Ready after {:.1f} s; starting the others anyway",
                     monitor_deadline);
    }
  }
  if (!outcome_) {
    for (const char* name : {"planner", "plant", "controller", "telemetry"}) {
      const auto* p = e_.process(name);
      if (p && p->enabled && !spawn(*p)) break;
    }
  }
  if (!outcome_) {
    const auto all_ready = [&] {
      for (const auto& p : e_.processes)
        if (p.enabled && !ready(p.name)) return false;
      return true;
    };
    if (wait_until(all_ready, discovery_deadline, "discovery")) {
      discovery_s_ = seconds_since(t0_);
      spdlog::info("launch: all {} services Ready after {:.2f} s: Start",
                   std::count_if(e_.processes.begin(), e_.processes.end(),
                                 [](const auto& p) { return p.enabled; }),
                   discovery_s_);
      start_extra_children();
      if (o_.extra_ready && !extra_.empty()) {
        const double t_ready = seconds_since(t0_);
        const auto ready_or_deadline = [&] { return o_.extra_ready() || seconds_since(t0_) - t_ready > discovery_deadline; };
        if (wait_until(ready_or_deadline, std::numeric_limits<double>::infinity(), "extra children") && !o_.extra_ready())
          spdlog::warn("launch: the accompanying programs not ready after {:.1f} s: Start anyway", discovery_deadline);
      }
    }
    if (!outcome_ && discovery_s_ >= 0.0) {
      write_control(dds::ExperimentCommand::Start);
      start_s_ = seconds_since(t0_);
      last_plant_change_s_ = start_s_;
    }
  }

  // Supervision until the run ends.
  while (!outcome_ && start_s_ >= 0.0) {
    if (!step()) break;
    if (o_.on_tick) o_.on_tick(tick());
    if (sup_.all_exited()) break;
    const double now = seconds_since(t0_);
    // The plant is done, and the monitor (which writes the run folder) too: Stop the rest. The
    // others may wait for Stop by design; finish_grace_s bounds a monitor that never says done.
    if (plant_done_ && done("monitor")) {
      if (bar_drawn_) std::fputc('\n', stderr), bar_drawn_ = false;
      spdlog::info("launch: plant and monitor done: stopping the rest");
      break;
    }
    if (plant_done_ && now - plant_done_s_ > o_.finish_grace_s) {
      spdlog::warn("launch: plant done {:.1f} s ago, monitor not: stopping everything",
                   now - plant_done_s_);
      break;
    }
    if (!plant_done_ && now - last_plant_change_s_ > o_.stall_timeout_s) {
      fail(Outcome::Aborted, "stalled: plant time stuck at " + std::to_string(last_plant_t_) +
                                 " s for " + std::to_string(o_.stall_timeout_s) + " s");
      break;
    }
    progress(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!outcome_ && plant_done_) outcome_ = Outcome::Completed;
  if (!outcome_) fail(Outcome::Failed, "the processes ended before the plant finished");
  progress(true);
  if (bar_drawn_) std::fputc('\n', stderr), bar_drawn_ = false;

  if (o_.before_stop) o_.before_stop(tick());
  stop_everything(*outcome_ == Outcome::Completed || *outcome_ == Outcome::Interrupted);
  // The accompanying programs after the services: a recorder gets the last samples and the final
  // states, a viewer shows them (and keeps them extra_linger_s unless interrupted).
  stop_extra_children();
  close_dds();
  shm_removed_ = clean_fastdds_shm(shm_before_);
  if (!shm_removed_.empty())
    spdlog::info("launch: removed {} Fast DDS segment(s) left in /dev/shm", shm_removed_.size());

  // A process that failed for good, or needed SIGKILL, fails the run even if the plant finished.
  bool any_failed = false;
  for (const auto& r : sup_.records()) {
    const auto* p = e_.process(r.name);
    if (r.failed() && !(p && p->name == "telemetry")) any_failed = true;
  }
  if (*outcome_ == Outcome::Completed && any_failed) {
    outcome_ = Outcome::Failed;
    reason_ = "a process failed without recovery (see processes in launcher.json)";
  }
  // "Done" is not "ran the whole scenario": the monitor's summary says whether the run was
  // complete and stayed bounded (a diverged run is a result, like `dcalnet sim`'s exit 3).
  if (*outcome_ == Outcome::Completed) {
    const json summary = read_json_file(out_ / "summary.json");
    if (!summary.is_object()) {
      outcome_ = Outcome::Failed;
      reason_ = "the monitor wrote no readable summary.json";
    } else if (!summary.value("bounded", true)) {
      outcome_ = Outcome::Diverged;
      reason_ = "the run diverged at t = " + std::to_string(summary.value("stopped_at", -1.0)) +
                " s: " + summary.value("unbounded_reason", std::string("?"));
    } else if (!summary.value("complete", true)) {
      outcome_ = Outcome::Failed;
      reason_ = "the run stopped early at t = " + std::to_string(summary.value("stopped_at", -1.0)) +
                " s: " + summary.value("stop_reason", std::string("?"));
    }
    if (*outcome_ != Outcome::Completed) note("summary", "monitor", reason_);
  }
  const bool figures = *outcome_ == Outcome::Completed || *outcome_ == Outcome::Diverged;
  if (figures && o_.figures && fs::exists(out_ / "timeseries.csv")) {
    try {
      o_.figures(out_, e_);
    } catch (const std::exception& err) {
      spdlog::warn("launch: figures: {}", err.what());
    }
  }
  int code = *outcome_ == Outcome::Completed     ? kExitCompleted
             : *outcome_ == Outcome::Interrupted ? kExitInterrupted
             : *outcome_ == Outcome::Diverged    ? kExitDiverged
                                                 : kExitFailed;
  const char* words_lc[] = {"completed", "failed", "aborted", "interrupted", "diverged"};
  std::string word = words_lc[static_cast<int>(*outcome_)];
  if (o_.outcome) {  // e.g. completed but degraded (4): the caller's rules
    RunOutcome ro{word, code, reason_, read_json_file(out_ / "summary.json"), read_json_file(out_ / "network.json")};
    if (const auto c = o_.outcome(ro)) {
      if (*c != code) note("outcome", "", "exit code " + std::to_string(code) + " -> " + std::to_string(*c));
      code = *c;
      if (ro.outcome != word) note("outcome", "", word + " -> " + ro.outcome + ": " + ro.reason);
      word = ro.outcome;
      reason_ = ro.reason;
    }
  }
  outcome_word_ = word;
  write_launcher_json(code);
  std::string shown = word;
  if (word != "completed" && word != "interrupted")
    std::transform(shown.begin(), shown.end(), shown.begin(), [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  spdlog::info("launch: {} in {:.1f} s: {}{}", shown, seconds_since(t0_), out_.string(),
               reason_.empty() ? "" : " (" + reason_ + ")");
  return code;
}

void Run::write_launcher_json(int exit_code) {
  const char* words[] = {"completed", "failed", "aborted", "interrupted", "diverged"};
  json procs = json::array();
  for (const auto& r : sup_.records()) {
    const auto* p = e_.process(r.name);
    json runs = json::array();
    long peak_kb = -1;  // the largest of its lives
    for (const auto& run : r.runs) {
      json j = {{"pid", run.pid}, {"started_s", run.started_s}, {"ended_s", run.ended_s},
                {"stopped_by_launcher", run.stopped_by_launcher},
                {"killed_by_launcher", run.killed_by_launcher}};
      if (run.status) {
        j["exit"] = run.status->text();
        j["exit_code"] = run.status->signaled ? json(nullptr) : json(run.status->code);
        j["signal"] = run.status->signaled ? json(run.status->signal) : json(nullptr);
        // The kernel's accounting of that life (wait4): memory that grows with the run shows here.
        j["peak_rss_mb"] =
            run.status->max_rss_kb >= 0 ? json(static_cast<double>(run.status->max_rss_kb) / 1024.0) : json(nullptr);
        j["cpu_user_s"] = run.status->user_s;
        j["cpu_system_s"] = run.status->system_s;
        peak_kb = std::max(peak_kb, run.status->max_rss_kb);
      }
      runs.push_back(j);
    }
    const auto v = views_.find(r.name);
    json last = nullptr;
    if (v != views_.end() && v->second.seen)
      last = {{"state", std::string(state_name(v->second.state))}, {"t", v->second.t},
              {"detail", v->second.detail}, {"beats", v->second.beats}};
    const json realtime = {{"observed", v != views_.end() ? v->second.realtime : json(nullptr)}};
    procs.push_back({{"name", r.name}, {"backend", p ? p->backend : ""},
                     {"command", spec_of(*p).spawn.argv}, {"log", "logs/" + r.name + ".log"},
                     {"restart_policy", r.restart}, {"max_restarts", r.max_restarts},
                     {"restarts", r.restarts()}, {"failed", r.failed()},
                     {"peak_rss_mb", peak_kb >= 0 ? json(static_cast<double>(peak_kb) / 1024.0) : json(nullptr)},
                     {"realtime", realtime}, {"runs", runs},
                     {"last_heartbeat", last},
                     {"stats", v != views_.end() ? v->second.stats : json(nullptr)}});
  }
  const double wall = seconds_since(t0_);
  json j = {
      {"experiment", e_.name},
      {"source", e_.source_file},
      {"out", fs::absolute(out_).string()},
      {"mode", std::string(experiment::to_string(e_.mode))},
      {"law", std::string(control::to_string(e_.law))},
      {"backend", e_.backend},
      {"domains", {{"control", e_.control_domain}, {"telemetry", e_.telemetry_domain}}},
      {"scenario", e_.scenario.name},
      {"duration_s", e_.scenario.duration},
      {"started", iso_now()},
      {"outcome", outcome_word_.empty() ? std::string(words[static_cast<int>(*outcome_)]) : outcome_word_},
      {"reason", reason_},
      {"exit_code", exit_code},
      {"wall_time_s", wall},
      {"discovery_s", discovery_s_},
      {"run_s", start_s_ >= 0.0 ? (plant_done_ ? plant_done_s_ : wall) - start_s_ : -1.0},
      {"plant_t_last", last_plant_t_},
      {"restarts_total", 0},
      {"processes", procs},
      {"outages", outages_},
      {"killed", killed_},
      {"alarms", alarms_},
      {"foreign_heartbeat_pids", std::vector<pid_t>(foreign_pids_.begin(), foreign_pids_.end())},
      {"shm_removed", shm_removed_},
      {"events", events_},
      {"extra", [&] {
         json a = json::array();
         for (const auto& c : extra_)
           a.push_back({{"name", c->name()}, {"pid", c->pid()},
                        {"exit", c->status() ? json(c->status()->text()) : json(nullptr)}});
         return a;
       }()},
  };
  int restarts = 0;
  for (const auto& r : sup_.records()) restarts += r.restarts();
  j["restarts_total"] = restarts;
  // The record's completeness, as the monitor wrote it: the plant steps it does not hold, [from,
  // to) (a restarted monitor's outage; rows + gap_rows = steps done). null: no network.json.
  {
    const json net = read_json_file(out_ / "network.json");
    const json* m = net.is_object() && net.contains("monitor") ? &net["monitor"] : nullptr;
    j["record"] = m && m->is_object() && m->contains("gaps")
                      ? json{{"rows", m->value("rows", json(nullptr))}, {"lives", m->value("lives", json(nullptr))},
                             {"gap_rows", m->value("gap_rows", json(nullptr))}, {"gaps", (*m)["gaps"]}}
                      : json(nullptr);
  }
  if (o_.extend_report) o_.extend_report(j);
  std::ofstream(out_ / "launcher.json") << j.dump(2) << "\n";
}

}  // namespace

fs::path default_out(const std::string& name) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return fs::path("runs") / (name + "-" + buf);
}

experiment::Experiment resolve(const LaunchOptions& o) {
  experiment::Experiment e = experiment::load_experiment(o.experiment_file);
  if (o.mode) e.mode = *o.mode;
  if (o.dds) experiment::set_backend_all(e, *o.dds);
  if (o.control_domain) e.control_domain = *o.control_domain;
  if (o.telemetry_domain) e.telemetry_domain = *o.telemetry_domain;
  if (o.duration_s) {
    const double d = *o.duration_s;
    // One step at least, and no more than the scenario format allows (validate checks the rest).
    if (!std::isfinite(d) || !(d >= e.scenario.control_period))
      throw std::invalid_argument("command line: --duration = '" + std::to_string(d) +
                                  "': must be a finite number of seconds >= the control period (" +
                                  std::to_string(e.scenario.control_period) + " s)");
    e.scenario.duration = d;
    scenario::validate(e.scenario);
  }
  if (o.adjust_experiment) o.adjust_experiment(e);
  experiment::validate(e);
  return e;
}

std::vector<std::string> run_folder_entries() {
  return {"launcher.json", "experiment.yaml", "timeseries.csv", "analysis.csv", "summary.json",
          "scenario.yaml", "network.json", "timeseries.csv.partial", "analysis.csv.partial", "logs",
          "timeseries.csv.prev", "monitor.resume.json",
          "run.mcap", "recording.json", "watch.json"};
}

std::string preflight(const LaunchOptions& o, const experiment::Experiment& e, const fs::path& out,
                      const fs::path& bin_dir) {
  if (std::find(std::begin(kLogLevels), std::end(kLogLevels), o.service_log_level) == std::end(kLogLevels))
    return "--service-log-level = '" + o.service_log_level + "': expected trace | debug | info | warn | error | "
           "critical | off";
  try {  // the DDS files: bad ones are bad input, not a failed run
    (void)dds::load_transport(e.transport_file);
    for (const char* prof : {"control_state", "control_command", "table_window", "estimate", "truth", "telemetry", "status",
                             "heartbeat", "experiment_control"})
      (void)dds::load_qos_profile(e.qos_file, prof);
    for (const auto role : {loop::LinkRole::State, loop::LinkRole::Command}) (void)loop::link_config(e, role);
  } catch (const std::exception& err) {
    return err.what();
  }
  for (const auto& p : e.processes) {
    const fs::path exe = bin_dir / ("dcalnet-" + p.name);
    if (p.enabled && ::access(exe.c_str(), X_OK) != 0)
      return "service program " + exe.string() + " not found (build it, or set --bin-dir)";
  }
  if (!o.force) {
    // A monitor's unfinished record too: a new run's monitor would take it for its own earlier life.
    for (const char* f : {"launcher.json", "timeseries.csv", "experiment.yaml", "timeseries.csv.partial",
                          "timeseries.csv.prev", "monitor.resume.json"})
      if (fs::exists(out / f))
        return out.string() + " already holds a run (" + f + " exists): choose another --out, or --force to replace it";
  }
  return {};
}

int run_launch(const LaunchOptions& o) {
  experiment::Experiment e;
  try {
    e = resolve(o);
  } catch (const std::exception& err) {  // ExperimentError, ScenarioError: file, key, value
    spdlog::error("{}", err.what());
    return kExitBadInput;
  }
  const fs::path out = fs::absolute(o.out.empty() ? default_out(e.name) : o.out).lexically_normal();
  fs::path bin_dir = o.bin_dir;
  if (bin_dir.empty()) {
    const char* env = std::getenv("DCALNET_BIN_DIR");
    bin_dir = env && *env ? fs::path(env) : self_dir();
  }
  if (const std::string problem = preflight(o, e, out, bin_dir); !problem.empty()) {
    spdlog::error("launch: {}", problem);
    return kExitBadInput;
  }
  if (o.force) {  // a finished run is replaced only when asked, and only its own files
    std::error_code ec;
    for (const auto& f : run_folder_entries()) fs::remove_all(out / f, ec);
    if (fs::exists(out, ec))
      for (const auto& entry : fs::directory_iterator(out, ec))
        if (const std::string n = entry.path().filename().string();
            n.rfind("fig_", 0) == 0 || n.rfind("timeseries.life", 0) == 0)  // figures; records kept beside
          fs::remove(entry.path(), ec);
  }
  LaunchOptions resolved = o;
  resolved.bin_dir = bin_dir;
  Run run(resolved, std::move(e), out);
  return run.execute();
}

}  // namespace dcalnet::launcher
