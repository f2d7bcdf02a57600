#include "system_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

namespace dcalnet::systest {

fs::path bin_dir() { return fs::path(DCALNET_BIN_DIR); }
fs::path source_dir() { return fs::path(DCALNET_SOURCE_DIR); }

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(DCALNET_TEST_RUNS_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

KeepOnFailure::~KeepOnFailure() {
  if (!::testing::Test::HasFailure()) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
}

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, false);
}

fs::path write_scenario(const fs::path& dir, const std::string& name, double duration,
                        scenario::Scenario* out) {
  scenario::Scenario s = scenario::load_scenario(source_dir() / "deploy/scenarios" / (name + ".yaml"));
  if (duration > 0.0) {
    s.duration = duration;
    scenario::validate(s);
  }
  const fs::path p = dir / (name + ".yaml");
  write_file(p, scenario::to_yaml(s));
  if (out) *out = scenario::load_scenario(p);  // exactly what the services will read
  return p;
}

fs::path write_experiment(const fs::path& dir, const ExperimentSpec& s) {
  std::ostringstream y;
  y << "name: " << s.name << "\n"
    << "scenario: " << s.scenario_file.string() << "\n"
    << "law: " << s.law << "\n"
    << "mode: " << s.mode << "\n"
    << "backend: " << s.backend << "\n"
    // Private domains per test: tests (and other people's runs) on this host cannot cross-talk.
    << "domains: {control: " << s.control_domain << ", telemetry: " << s.control_domain + 1 << "}\n"
    << "discovery_timeout_s: 30\n"
    << s.extra;
  const fs::path p = dir / (s.name + ".yaml");
  write_file(p, y.str());
  return p;
}

Launch::Launch(const fs::path& experiment, const fs::path& out, const std::vector<std::string>& extra)
    : log_(out.parent_path() / (out.filename().string() + "-launch.log")) {
  std::vector<std::string> argv = {(bin_dir() / "dcalnet").string(), "launch", experiment.string(),
                                   "--out", out.string(), "--no-figures", "--no-progress",
                                   "--service-log-level", "info"};
  for (const auto& a : extra) argv.push_back(a);
  fs::remove(log_);
  child_ = std::make_unique<launcher::Child>(launcher::SpawnSpec{"launch", argv, log_, {}});
}

std::optional<launcher::ExitStatus> Launch::wait(std::chrono::seconds timeout) {
  return child_->wait_for(timeout);
}

bool Launch::wait_for_log(const std::string& text, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (log_text().find(text) != std::string::npos) return true;
    if (child_->poll()) return log_text().find(text) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

std::vector<ProcInfo> children_of(pid_t parent) {
  std::vector<ProcInfo> out;
  for (const auto& d : fs::directory_iterator("/proc")) {
    const std::string n = d.path().filename().string();
    if (n.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream st(d.path() / "stat");
    std::string line;
    if (!std::getline(st, line)) continue;
    const auto rp = line.rfind(')');
    if (rp == std::string::npos) continue;
    std::istringstream rest(line.substr(rp + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent || state == 'Z') continue;
    std::ifstream cl(d.path() / "cmdline");
    std::string argv0;
    std::getline(cl, argv0, '\0');
    out.push_back({static_cast<pid_t>(std::stol(n)), fs::path(argv0).filename().string()});
  }
  return out;
}

std::vector<pid_t> wait_gone(const std::vector<pid_t>& pids, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  std::vector<pid_t> alive;
  do {
    alive.clear();
    for (pid_t p : pids)
      if (launcher::process_alive(p)) alive.push_back(p);
    if (alive.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  } while (std::chrono::steady_clock::now() < end);
  return alive;
}

Csv read_csv(const fs::path& p) {
  Csv c;
  std::ifstream in(p);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::string cur;
    std::istringstream ss(l);
    while (std::getline(ss, cur, ',')) f.push_back(cur);
    return f;
  };
  if (std::getline(in, line)) c.header = split(line);
  while (std::getline(in, line))
    if (!line.empty()) c.rows.push_back(split(line));
  return c;
}

std::string compare_csv(const Csv& a, const Csv& b) {
  std::ostringstream r;
  if (a.header != b.header) {
    r << "headers differ\n";
    return r.str();
  }
  if (a.rows.size() != b.rows.size())
    r << "row counts differ: " << a.rows.size() << " vs " << b.rows.size() << "\n";
  const std::size_t n = std::min(a.rows.size(), b.rows.size());
  for (std::size_t c = 0; c < a.header.size(); ++c) {
    std::size_t differ = 0, first = 0;
    double max_abs = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& x = a.rows[i].at(c);
      const auto& y = b.rows[i].at(c);
      if (x == y) continue;
      if (differ++ == 0) first = i;
      max_abs = std::max(max_abs, std::abs(std::stod(x) - std::stod(y)));
    }
    if (differ)
      r << "column " << a.header[c] << ": " << differ << " rows differ, first at row " << first
        << " (t = " << a.rows[first].at(0) << ": " << a.rows[first].at(c) << " vs "
        << b.rows[first].at(c) << "), max |diff| " << max_abs << "\n";
  }
  return r.str();
}

std::string summary_line(const nlohmann::json& s) {
  std::ostringstream o;
  auto pair = [&](const char* k) {
    if (s.contains(k) && s[k].is_array() && s[k].size() >= 2)
      o << k << " = (" << s[k][0].get<double>() << ", " << s[k][1].get<double>() << ") ";
  };
  pair("rms_e");
  pair("rms_e_last4s");
  pair("max_abs_e");
  if (s.contains("theta_err_final")) o << "|theta~| final = " << s["theta_err_final"] << " ";
  if (s.contains("bounded")) o << "bounded = " << s["bounded"];
  return o.str();
}

}  // namespace dcalnet::systest
