// Strict YAML experiment parsing (same rules as scenarios): every map is checked for unknown and
// duplicate keys, every scalar for type and range; errors name file, dotted key and value.
#include "experiment/experiment.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include "linkemu/link_config.hpp"

#ifndef DCALNET_DEFAULT_DEPLOY_DIR
#define DCALNET_DEFAULT_DEPLOY_DIR "deploy"
#endif

namespace dcalnet::experiment {

namespace fs = std::filesystem;

namespace {

std::string compose(const std::string& file, const std::string& key, const std::string& value,
                    const std::string& what) {
  std::string s = file.empty() ? std::string("<experiment>") : file;
  if (!key.empty()) s += ": " + key + " = '" + value + "'";
  return s + ": " + what;
}

std::string fmt_double(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

std::string node_text(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

std::string line_of(const YAML::Node& n) {
  const auto m = n.Mark();
  if (m.is_null()) return "";
  return " (line " + std::to_string(m.line + 1) + ")";
}

std::string join(const std::string& path, const std::string& k) {
  return path.empty() ? k : path + "." + k;
}

template <typename Range>
std::string list_of(const Range& r) {
  std::string s;
  for (const auto& x : r) s += (s.empty() ? "" : ", ") + std::string(x);
  return s;
}

template <typename Range>
bool contains(const Range& r, std::string_view v) {
  return std::find(std::begin(r), std::end(r), v) != std::end(r);
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const YAML::Node& n, const std::string& why) const {
    throw ExperimentError(file_, key, node_text(n), why + line_of(n));
  }

  void check_map(const YAML::Node& n, const std::string& path,
                 std::initializer_list<std::string_view> allowed) const {
    if (!n.IsMap()) fail(path.empty() ? "(document)" : path, n, "expected a map");
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) fail(join(path, "?"), it->first, "keys must be plain names");
      const std::string k = it->first.Scalar();
      if (!contains(allowed, k))
        fail(join(path, k), it->second, "unknown key (allowed here: " + list_of(allowed) + ")");
      if (!seen.insert(k).second) fail(join(path, k), it->second, "key given twice");
    }
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, n, "expected a number");
    }
    if (!std::isfinite(v)) fail(key, n, "must be finite");
    return v;
  }
  double positive(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v > 0.0)) fail(key, n, "must be > 0");
    return v;
  }
  double non_negative(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v >= 0.0)) fail(key, n, "must be >= 0");
    return v;
  }

  std::uint64_t unsigned_int(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a non-negative integer");
    const std::string& s = n.Scalar();
    std::uint64_t v = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(key, n, "expected a non-negative integer");
    return v;
  }
  /// An integer in [lo, hi].
  std::int64_t integer(const YAML::Node& n, const std::string& key, std::int64_t lo,
                       std::int64_t hi) const {
    if (!n.IsScalar()) fail(key, n, "expected an integer");
    const std::string& s = n.Scalar();
    std::int64_t v = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(key, n, "expected an integer");
    if (v < lo || v > hi)
      fail(key, n, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }

  bool boolean(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected true or false");
    const std::string& s = n.Scalar();
    if (s == "true") return true;
    if (s == "false") return false;
    fail(key, n, "expected true or false");
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a string");
    return n.Scalar();
  }

  template <typename Range>
  std::string one_of(const YAML::Node& n, const std::string& key, const Range& allowed) const {
    const std::string s = text(n, key);
    if (!contains(allowed, s)) fail(key, n, "must be one of " + list_of(allowed));
    return s;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

const char* const kLaws[] = {"ecal", "dcal", "eccl", "dccl"};

/// "local", or a host of a hosts file (the launcher's --hosts writes it; the rule of
/// services/hosts/hosts_file.cpp: 1..13 characters a-z, 0-9, '-', starting with a letter).
bool valid_host(const std::string& h) {
  if (h == "local") return true;
  if (h.empty() || h.size() > 13 || !(h[0] >= 'a' && h[0] <= 'z')) return false;
  return std::all_of(h.begin(), h.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-'; });
}
const char* const kHostRule = "expected \"local\" or a host name of a hosts file (a-z, 0-9, '-', 1..13 characters)";
const char* const kModes[] = {"lockstep", "realtime"};

/// A path from the file: absolute as given, else against `base`; normalised.
fs::path resolve(const fs::path& base, const std::string& p) {
  if (p.empty()) return {};
  fs::path r = fs::path(p).is_absolute() ? fs::path(p) : base / p;
  return r.lexically_normal();
}

fs::path absolute_dir_of(const fs::path& file_label) {
  std::error_code ec;
  fs::path abs = fs::absolute(file_label, ec);
  if (ec) abs = file_label;
  return abs.parent_path();
}

ProcessSpec default_process(std::string_view name, const std::string& backend) {
  ProcessSpec p;
  p.name = std::string(name);
  p.backend = backend;
  p.enabled = name != "telemetry";  // telemetry is a viewer: off unless asked (2-core machines)
  return p;
}

void check_file(const std::string& file, const std::string& key, const fs::path& p,
                const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw ExperimentError(file, key, p.string(), std::string("no such ") + what + " file");
}

}  // namespace

ExperimentError::ExperimentError(std::string file, std::string key, std::string value,
                                 const std::string& what)
    : std::runtime_error(compose(file, key, value, what)),
      file_(std::move(file)),
      key_(std::move(key)),
      value_(std::move(value)) {}

std::string_view to_string(Mode m) { return m == Mode::Realtime ? "realtime" : "lockstep"; }

std::optional<Mode> mode_from_string(std::string_view s) {
  if (s == "realtime") return Mode::Realtime;
  if (s == "lockstep") return Mode::Lockstep;
  return std::nullopt;
}

const ProcessSpec* Experiment::process(const std::string& n) const {
  for (const auto& p : processes)
    if (p.name == n) return &p;
  return nullptr;
}
ProcessSpec* Experiment::process(const std::string& n) {
  for (auto& p : processes)
    if (p.name == n) return &p;
  return nullptr;
}

fs::path default_deploy_dir() {
  if (const char* env = std::getenv("DCALNET_DEPLOY_DIR"); env && *env) return fs::path(env);
  return fs::path(DCALNET_DEFAULT_DEPLOY_DIR);
}

void set_backend_all(Experiment& e, std::string_view backend) {
  e.backend = std::string(backend);
  for (auto& p : e.processes) p.backend = std::string(backend);
}

namespace {
struct Bad {
  const std::string& file;
  [[noreturn]] void operator()(const std::string& key, const std::string& value,
                               const std::string& why) const {
    throw ExperimentError(file, key, value, why);
  }
};
}  // namespace

void validate(const Experiment& e) {
  const std::string& f = e.source_file;
  const Bad bad{f};
  if (e.name.empty()) bad("name", "", "must not be empty");
  if (!contains(kBackends, e.backend)) bad("backend", e.backend, "must be one of cyclone, fastdds");
  for (auto [k, d] : {std::pair{"domains.control", e.control_domain},
                      std::pair{"domains.telemetry", e.telemetry_domain}})
    if (d < 0 || d > kMaxDomainId)
      bad(k, std::to_string(d), "must be in [0, " + std::to_string(kMaxDomainId) + "]");
  if (e.control_domain == e.telemetry_domain)
    bad("domains.telemetry", std::to_string(e.telemetry_domain),
        "must differ from domains.control (the control loop has a domain of its own)");
  check_file(f, "dds.qos", e.qos_file, "QoS profile");
  check_file(f, "dds.transport", e.transport_file, "transport profile");
  if (e.links_file.empty()) {
    if (e.state_link != "none") bad("links.state", e.state_link, "needs links.file");
    if (e.command_link != "none") bad("links.command", e.command_link, "needs links.file");
  } else {
    check_file(f, "links.file", e.links_file, "links");
    std::map<std::string, linkemu::LinkConfig> links;
    try {
      links = linkemu::load_links_file(e.links_file);
    } catch (const linkemu::LinkConfigError& err) {
      bad("links.file", e.links_file.string(), err.what());
    }
    for (auto [k, name] : {std::pair{"links.state", &e.state_link},
                           std::pair{"links.command", &e.command_link}}) {
      if (*name == "none" || links.count(*name)) continue;
      std::string names = "none";
      for (const auto& [n, _] : links) names += ", " + n;
      bad(k, *name, "no such link in " + e.links_file.string() + " (there: " + names + ")");
    }
  }
  if (e.table_chunk_rows < 1 || e.table_chunk_rows > 100000)
    bad("table_chunk_rows", std::to_string(e.table_chunk_rows), "must be in [1, 100000]");
  if (!(e.discovery_timeout_s > 0.0) || !std::isfinite(e.discovery_timeout_s))
    bad("discovery_timeout_s", fmt_double(e.discovery_timeout_s), "must be > 0");

  const auto& c = e.controller;
  if (c.hold_periods < 0) bad("controller.hold_periods", std::to_string(c.hold_periods), "must be >= 0");
  if (!(c.damping >= 0.0) || !std::isfinite(c.damping))
    bad("controller.damping", fmt_double(c.damping), "must be >= 0");
  if (!(c.state_deadline_s > 0.0) || !std::isfinite(c.state_deadline_s))
    bad("controller.state_deadline_s", fmt_double(c.state_deadline_s), "must be > 0");

  const auto& p = e.plant;
  const int n = static_cast<int>(e.scenario.q0.size());
  if (p.torque_limit.size() != n && p.torque_limit.size() != 0)
    bad("plant.torque_limit", "<" + std::to_string(p.torque_limit.size()) + " entries>",
        "expected " + std::to_string(n) + " entries (one per joint), or [] for no clamp");
  for (int i = 0; i < p.torque_limit.size(); ++i)
    if (!(p.torque_limit(i) > 0.0) || !std::isfinite(p.torque_limit(i)))
      bad("plant.torque_limit[" + std::to_string(i) + "]", fmt_double(p.torque_limit(i)),
          "must be > 0");
  if (p.max_command_age_steps < 1)
    bad("plant.max_command_age_steps", std::to_string(p.max_command_age_steps), "must be >= 1");
  if (p.safe_hold_after < 1)
    bad("plant.safe_hold_after", std::to_string(p.safe_hold_after), "must be >= 1");
  if (!(p.safe_hold_damping >= 0.0) || !std::isfinite(p.safe_hold_damping))
    bad("plant.safe_hold_damping", fmt_double(p.safe_hold_damping), "must be >= 0");
  if (!(p.lockstep_timeout_s > 0.0) || !std::isfinite(p.lockstep_timeout_s))
    bad("plant.lockstep_timeout_s", fmt_double(p.lockstep_timeout_s), "must be > 0");

  std::set<std::string> seen;
  for (const auto& pr : e.processes) {
    const std::string k = "processes." + pr.name;
    if (!contains(kServices, pr.name))
      bad("processes", pr.name, "unknown service (known: " + list_of(kServices) + ")");
    if (!seen.insert(pr.name).second) bad("processes", pr.name, "service given twice");
    if (!contains(kBackends, pr.backend))
      bad(k + ".backend", pr.backend, "must be one of cyclone, fastdds");
    if (!valid_host(pr.host)) bad(k + ".host", pr.host, kHostRule);
    if (pr.max_restarts < 0) bad(k + ".max_restarts", std::to_string(pr.max_restarts), "must be >= 0");
  }
  // The loop cannot run without these four; telemetry is optional.
  for (const char* req : {"planner", "controller", "plant", "monitor"}) {
    const ProcessSpec* pr = e.process(req);
    if (!pr) bad("processes", req, "missing service");
    if (!pr->enabled)
      bad(std::string("processes.") + req + ".enabled", "false",
          "the experiment cannot run without it (only telemetry may be disabled)");
  }
}

Experiment parse_experiment(const std::string& yaml_text, const fs::path& file_label) {
  const std::string label = file_label.string();
  const Reader rd(label);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& err) {
    throw ExperimentError(label, "", "",
                          "malformed YAML at line " + std::to_string(err.mark.line + 1) +
                              ", column " + std::to_string(err.mark.column + 1) + ": " + err.msg);
  }
  if (root.IsNull()) throw ExperimentError(label, "", "", "empty experiment file");
  rd.check_map(root, "",
               {"name", "scenario", "scenario_file", "law", "mode", "backend", "domains", "dds",
                "links", "seed", "robot_id", "table_chunk_rows", "discovery_timeout_s",
                "controller", "plant", "processes"});

  const fs::path base = absolute_dir_of(file_label);
  const fs::path deploy = default_deploy_dir();
  Experiment e;
  e.source_file = label;
  e.name = file_label.stem().string();
  if (auto n = root["name"]) e.name = rd.text(n, "name");

  // The scenario first: its n sizes the torque limits, its seed is the default seed.
  const YAML::Node sc = root["scenario"];
  if (!sc) throw ExperimentError(label, "scenario", "", "required (a scenario file or map)");
  try {
    if (sc.IsScalar()) {
      if (root["scenario_file"])
        rd.fail("scenario_file", root["scenario_file"], "only allowed beside an inline scenario");
      e.scenario_file = resolve(base, sc.Scalar());
      if (e.scenario_file.empty()) rd.fail("scenario", sc, "must not be empty");
      e.scenario = scenario::load_scenario(e.scenario_file);
    } else if (sc.IsMap()) {
      if (auto n = root["scenario_file"]) e.scenario_file = resolve(base, rd.text(n, "scenario_file"));
      YAML::Emitter em;
      em << sc;
      e.scenario = scenario::parse_scenario(em.c_str(), label + " (inline scenario)");
    } else {
      rd.fail("scenario", sc, "expected a scenario file path or a scenario map");
    }
  } catch (const scenario::ScenarioError& err) {
    // Keep the scenario's own file/key/value: that is where the bad value is.
    throw ExperimentError(err.file(), err.key().empty() ? "scenario" : "scenario." + err.key(),
                          err.value(), std::string("in the scenario of ") + label + ": " + err.what());
  }

  if (auto n = root["law"]) {
    const std::string s = rd.one_of(n, "law", kLaws);
    e.law = *control::law_from_string(s);
  }
  if (auto n = root["mode"]) e.mode = *mode_from_string(rd.one_of(n, "mode", kModes));
  if (auto n = root["backend"]) e.backend = rd.one_of(n, "backend", kBackends);

  if (auto d = root["domains"]) {
    rd.check_map(d, "domains", {"control", "telemetry"});
    if (auto n = d["control"]) e.control_domain = static_cast<int>(rd.integer(n, "domains.control", 0, kMaxDomainId));
    if (auto n = d["telemetry"]) e.telemetry_domain = static_cast<int>(rd.integer(n, "domains.telemetry", 0, kMaxDomainId));
  }

  e.qos_file = (deploy / "qos/dcalnet.yaml").lexically_normal();
  e.transport_file = (deploy / "dds/loopback.yaml").lexically_normal();
  if (auto d = root["dds"]) {
    rd.check_map(d, "dds", {"qos", "transport"});
    if (auto n = d["qos"]) e.qos_file = resolve(base, rd.text(n, "dds.qos"));
    if (auto n = d["transport"]) e.transport_file = resolve(base, rd.text(n, "dds.transport"));
    if (e.qos_file.empty()) rd.fail("dds.qos", d["qos"], "must not be empty");
    if (e.transport_file.empty()) rd.fail("dds.transport", d["transport"], "must not be empty");
  }
  if (auto l = root["links"]) {
    rd.check_map(l, "links", {"file", "state", "command"});
    if (auto n = l["file"]) e.links_file = resolve(base, rd.text(n, "links.file"));
    if (auto n = l["state"]) e.state_link = rd.text(n, "links.state");
    if (auto n = l["command"]) e.command_link = rd.text(n, "links.command");
  }

  e.seed = e.scenario.seed;
  if (auto n = root["seed"]) e.seed = rd.unsigned_int(n, "seed");
  if (auto n = root["robot_id"])
    e.robot_id = static_cast<std::uint32_t>(rd.integer(n, "robot_id", 0, 0xffffffffLL));
  if (auto n = root["table_chunk_rows"])
    e.table_chunk_rows = static_cast<std::uint32_t>(rd.integer(n, "table_chunk_rows", 1, 100000));
  if (auto n = root["discovery_timeout_s"]) e.discovery_timeout_s = rd.positive(n, "discovery_timeout_s");

  if (auto c = root["controller"]) {
    rd.check_map(c, "controller", {"hold_periods", "damping", "state_deadline_s"});
    if (auto n = c["hold_periods"])
      e.controller.hold_periods = static_cast<int>(rd.integer(n, "controller.hold_periods", 0, 1000000));
    if (auto n = c["damping"]) e.controller.damping = rd.non_negative(n, "controller.damping");
    if (auto n = c["state_deadline_s"]) e.controller.state_deadline_s = rd.positive(n, "controller.state_deadline_s");
  }

  const int joints = static_cast<int>(e.scenario.q0.size());
  e.plant.torque_limit = Vec(0);
  if (auto p = root["plant"]) {
    rd.check_map(p, "plant", {"torque_limit", "max_command_age_steps", "safe_hold_after",
                              "safe_hold_damping", "lockstep_timeout_s"});
    if (auto n = p["torque_limit"]) {
      if (!n.IsSequence() || (static_cast<int>(n.size()) != joints && n.size() != 0))
        rd.fail("plant.torque_limit", n,
                "expected a list of " + std::to_string(joints) +
                    " numbers (one per joint), or [] for no clamp");
      e.plant.torque_limit = Vec(static_cast<Eigen::Index>(n.size()));
      for (int i = 0; i < static_cast<int>(n.size()); ++i)
        e.plant.torque_limit(i) = rd.positive(n[static_cast<std::size_t>(i)],
                                              "plant.torque_limit[" + std::to_string(i) + "]");
    }
    if (auto n = p["max_command_age_steps"])
      e.plant.max_command_age_steps = static_cast<int>(rd.integer(n, "plant.max_command_age_steps", 1, 1000000));
    if (auto n = p["safe_hold_after"])
      e.plant.safe_hold_after = static_cast<int>(rd.integer(n, "plant.safe_hold_after", 1, 1000000));
    if (auto n = p["safe_hold_damping"]) e.plant.safe_hold_damping = rd.non_negative(n, "plant.safe_hold_damping");
    if (auto n = p["lockstep_timeout_s"]) e.plant.lockstep_timeout_s = rd.positive(n, "plant.lockstep_timeout_s");
  }

  for (auto s : kServices) e.processes.push_back(default_process(s, e.backend));
  if (auto ps = root["processes"]) {
    rd.check_map(ps, "processes", {"planner", "controller", "plant", "monitor", "telemetry"});
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      const std::string name = it->first.Scalar();
      const std::string path = "processes." + name;
      const YAML::Node pn = it->second;  // a copy: *it is a temporary
      ProcessSpec& spec = *e.process(name);
      if (pn.IsNull()) continue;  // "telemetry:" alone = the defaults
      rd.check_map(pn, path, {"backend", "host", "enabled", "restart", "max_restarts", "extra_args"});
      if (auto n = pn["backend"]) spec.backend = rd.one_of(n, path + ".backend", kBackends);
      if (auto n = pn["host"]) {
        spec.host = rd.text(n, path + ".host");
        if (!valid_host(spec.host)) rd.fail(path + ".host", n, kHostRule);
      }
      if (auto n = pn["enabled"]) spec.enabled = rd.boolean(n, path + ".enabled");
      if (auto n = pn["restart"]) spec.restart = rd.boolean(n, path + ".restart");
      if (auto n = pn["max_restarts"])
        spec.max_restarts = static_cast<int>(rd.integer(n, path + ".max_restarts", 0, 1000));
      if (auto n = pn["extra_args"]) {
        if (!n.IsSequence()) rd.fail(path + ".extra_args", n, "expected a list of strings");
        spec.extra_args.clear();
        for (std::size_t i = 0; i < n.size(); ++i)
          spec.extra_args.push_back(rd.text(n[i], path + ".extra_args[" + std::to_string(i) + "]"));
      }
    }
  }

  validate(e);
  return e;
}

Experiment load_experiment(const fs::path& file) {
  const std::string label = file.string();
  std::error_code ec;
  if (!fs::exists(file, ec)) throw ExperimentError(label, "", "", "no such experiment file");
  if (fs::is_directory(file, ec))
    throw ExperimentError(label, "", "", "is a directory, not an experiment file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ExperimentError(label, "", "", "cannot open experiment file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_experiment(ss.str(), file);
}

namespace {

std::string abs_text(const fs::path& p) {
  if (p.empty()) return "";
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  return (ec ? p : a).lexically_normal().string();
}

void kv(YAML::Emitter& e, const char* k, double v) {
  e << YAML::Key << k << YAML::Value << fmt_double(v);
}
void kv(YAML::Emitter& e, const char* k, const std::string& v) {
  e << YAML::Key << k << YAML::Value << YAML::DoubleQuoted << v;
}
void kv_int(YAML::Emitter& e, const char* k, std::int64_t v) {
  e << YAML::Key << k << YAML::Value << std::to_string(v);
}

}  // namespace

std::string to_yaml(const Experiment& x) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  kv(e, "name", x.name);
  kv(e, "scenario_file", abs_text(x.scenario_file));
  // The scenario's own resolved text, re-read as a node so that it nests as a map.
  e << YAML::Key << "scenario" << YAML::Value << YAML::Load(scenario::to_yaml(x.scenario));
  e << YAML::Key << "law" << YAML::Value << std::string(control::to_string(x.law));
  e << YAML::Key << "mode" << YAML::Value << std::string(to_string(x.mode));
  e << YAML::Key << "backend" << YAML::Value << x.backend;
  e << YAML::Key << "domains" << YAML::Value << YAML::BeginMap;
  kv_int(e, "control", x.control_domain);
  kv_int(e, "telemetry", x.telemetry_domain);
  e << YAML::EndMap;
  e << YAML::Key << "dds" << YAML::Value << YAML::BeginMap;
  kv(e, "qos", abs_text(x.qos_file));
  kv(e, "transport", abs_text(x.transport_file));
  e << YAML::EndMap;
  e << YAML::Key << "links" << YAML::Value << YAML::BeginMap;
  kv(e, "file", abs_text(x.links_file));
  kv(e, "state", x.state_link);
  kv(e, "command", x.command_link);
  e << YAML::EndMap;
  e << YAML::Key << "seed" << YAML::Value << std::to_string(x.seed);
  kv_int(e, "robot_id", x.robot_id);
  kv_int(e, "table_chunk_rows", x.table_chunk_rows);
  kv(e, "discovery_timeout_s", x.discovery_timeout_s);

  e << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  kv_int(e, "hold_periods", x.controller.hold_periods);
  kv(e, "damping", x.controller.damping);
  kv(e, "state_deadline_s", x.controller.state_deadline_s);
  e << YAML::EndMap;

  e << YAML::Key << "plant" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "torque_limit" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < x.plant.torque_limit.size(); ++i) e << fmt_double(x.plant.torque_limit(i));
  e << YAML::EndSeq;
  kv_int(e, "max_command_age_steps", x.plant.max_command_age_steps);
  kv_int(e, "safe_hold_after", x.plant.safe_hold_after);
  kv(e, "safe_hold_damping", x.plant.safe_hold_damping);
  kv(e, "lockstep_timeout_s", x.plant.lockstep_timeout_s);
  e << YAML::EndMap;

  e << YAML::Key << "processes" << YAML::Value << YAML::BeginMap;
  for (const auto& p : x.processes) {
    e << YAML::Key << p.name << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "backend" << YAML::Value << p.backend;
    kv(e, "host", p.host);
    e << YAML::Key << "enabled" << YAML::Value << (p.enabled ? "true" : "false");
    e << YAML::Key << "restart" << YAML::Value << (p.restart ? "true" : "false");
    kv_int(e, "max_restarts", p.max_restarts);
    e << YAML::Key << "extra_args" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& a : p.extra_args) e << YAML::DoubleQuoted << a;
    e << YAML::EndSeq;
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace dcalnet::experiment
