// Strict YAML scenario parsing: every map is checked for unknown and duplicate keys, every scalar
// for type and range, and every error names file, dotted key and offending value.
#include "scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string_view>

namespace dcalnet::scenario {

namespace {

std::string compose(const std::string& file, const std::string& key, const std::string& value,
                    const std::string& what) {
  std::string s = file.empty() ? std::string("<scenario>") : file;
  if (!key.empty()) s += ": " + key + " = '" + value + "'";
  return s + ": " + what;
}

std::string fmt_double(double v) {
  char buf[64];
  // Shortest round-trip form in %g style: 0.0003, not 3e-04.
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
  return std::string(buf, r.ptr);
}

/// A node as text for error messages: a scalar as written, anything else in flow style.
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

/// Parses one file: carries the label and builds dotted keys.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const YAML::Node& n, const std::string& why) const {
    throw ScenarioError(file_, key, node_text(n), why + line_of(n));
  }

  /// Requires a map and checks it has only `allowed` keys, each once.
  void check_map(const YAML::Node& n, const std::string& path,
                 std::initializer_list<std::string_view> allowed) const {
    if (!n.IsMap()) fail(path.empty() ? "(document)" : path, n, "expected a map");
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) fail(join(path, "?"), it->first, "keys must be plain names");
      const std::string k = it->first.Scalar();
      bool ok = false;
      for (auto a : allowed) ok = ok || (a == k);
      if (!ok) {
        std::string list;
        for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(join(path, k), it->second, "unknown key (allowed here: " + list + ")");
      }
      if (!seen.insert(k).second) fail(join(path, k), it->second, "key given twice");
    }
  }

  static std::string join(const std::string& path, const std::string& k) {
    return path.empty() ? k : path + "." + k;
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

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a string");
    return n.Scalar();
  }

  std::uint64_t unsigned_int(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a non-negative integer");
    const std::string& s = n.Scalar();
    std::uint64_t v = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || s.empty())
      fail(key, n, "expected a non-negative integer");
    return v;
  }

  /// A list of exactly `len` numbers.
  template <typename V>
  V vector(const YAML::Node& n, const std::string& key, int len) const {
    if (!n.IsSequence()) fail(key, n, "expected a list of " + std::to_string(len) + " numbers");
    if (static_cast<int>(n.size()) != len)
      fail(key, n, "expected " + std::to_string(len) + " entries, got " + std::to_string(n.size()));
    V v = V::Zero(len);
    for (int i = 0; i < len; ++i)
      v(i) = number(n[static_cast<std::size_t>(i)], key + "[" + std::to_string(i) + "]");
    return v;
  }

  // Optional fields: leave `out` untouched when the key is absent.
  void opt(const YAML::Node& map, const std::string& path, const char* k, double& out) const {
    if (auto n = map[k]) out = number(n, join(path, k));
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// ---- range checks, shared by parse (with the node for line numbers) and validate() ----

struct Checker {
  const std::string& file;
  [[noreturn]] void fail(const std::string& key, const std::string& value,
                         const std::string& why) const {
    throw ScenarioError(file, key, value, why);
  }
  void positive(const std::string& key, double v) const {
    if (!(v > 0.0) || !std::isfinite(v)) fail(key, fmt_double(v), "must be > 0");
  }
  void non_negative(const std::string& key, double v) const {
    if (!(v >= 0.0) || !std::isfinite(v)) fail(key, fmt_double(v), "must be >= 0");
  }
  void finite(const std::string& key, double v) const {
    if (!std::isfinite(v)) fail(key, fmt_double(v), "must be finite");
  }
  template <typename V>
  void length(const std::string& key, const V& v, int len) const {
    if (v.size() != len)
      fail(key, "<" + std::to_string(v.size()) + " entries>",
           "expected " + std::to_string(len) + " entries");
  }
};

/// true when `a` is an integer multiple of `b` (to 1e-9 relative).
bool is_multiple(double a, double b, long* ratio) {
  const double q = a / b;
  const long k = std::lround(q);
  if (ratio) *ratio = k;
  return k >= 1 && std::abs(q - static_cast<double>(k)) <= 1e-9 * std::max(1.0, q);
}

const char* kind_name(trajectory::TrajectorySpec::Kind k) {
  switch (k) {
    case trajectory::TrajectorySpec::Kind::MoveDwell: return "move_dwell";
    case trajectory::TrajectorySpec::Kind::Regulation: return "regulation";
    case trajectory::TrajectorySpec::Kind::Sinusoid: return "sinusoid";
  }
  return "?";
}

/// The node at a dotted key such as "controller.K[1]" (undefined when absent).
YAML::Node lookup(const YAML::Node& root, const std::string& key) {
  YAML::Node cur = root;
  std::size_t pos = 0;
  while (pos <= key.size()) {
    const std::size_t dot = key.find('.', pos);
    std::string part = key.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
    long index = -1;
    if (const auto br = part.find('['); br != std::string::npos) {
      index = std::strtol(part.c_str() + br + 1, nullptr, 10);
      part.resize(br);
    }
    if (!cur.IsMap() || !cur[part]) return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node next = cur[part];
    if (index >= 0) {
      if (!next.IsSequence() || static_cast<std::size_t>(index) >= next.size())
        return YAML::Node(YAML::NodeType::Undefined);
      YAML::Node elem = next[static_cast<std::size_t>(index)];
      next.reset(elem);  // rebind; `next = elem` would overwrite the document's node
    }
    cur.reset(next);
    if (dot == std::string::npos) break;
    pos = dot + 1;
  }
  return cur;
}

void parse_sinusoid(const Reader& rd, const YAML::Node& n, const std::string& path,
                    plant::Sinusoid& s) {
  rd.check_map(n, path, {"amplitude", "frequency_hz", "phase"});
  rd.opt(n, path, "amplitude", s.amplitude);
  rd.opt(n, path, "frequency_hz", s.frequency_hz);
  rd.opt(n, path, "phase", s.phase);
}

}  // namespace

ScenarioError::ScenarioError(std::string file, std::string key, std::string value,
                             const std::string& what)
    : std::runtime_error(compose(file, key, value, what)),
      file_(std::move(file)),
      key_(std::move(key)),
      value_(std::move(value)),
      reason_(what) {}

std::string to_string(FixedTheta f) {
  switch (f) {
    case FixedTheta::InitialTrue: return "initial_true";
    case FixedTheta::FinalTrue: return "final_true";
    case FixedTheta::Explicit: return "explicit";
  }
  return "?";
}

int Scenario::steps() const { return static_cast<int>(std::lround(duration / control_period)); }

int Scenario::record_every() const {
  return std::max(1, static_cast<int>(std::lround(record_period / control_period)));
}

plant::PlantConfig Scenario::plant_config() const {
  plant::PlantConfig c;
  c.substep = plant_substep;
  c.payload = payload;
  c.disturbances = disturbances;
  c.q0 = q0;
  c.qd0 = qd0;
  c.torque_limit = torque_limit;
  return c;
}

ParamVec Scenario::theta_fixed(const model::ArmModel& arm_model) const {
  switch (fixed_theta) {
    case FixedTheta::InitialTrue: return arm_model.theta(payload.at(0.0));
    case FixedTheta::FinalTrue: return arm_model.theta(payload.at(duration));
    case FixedTheta::Explicit: break;
  }
  return theta_fixed_explicit;
}

Scenario default_scenario() {
  Scenario s;
  s.name = "default";
  s.gains.K_diag.resize(kScaraParams);
  s.gains.K_diag << 5.0, 1.0, 1.0;  // SCENARIOS.md: K = diag(5, 1, 1)
  s.theta_hat0 = ParamVec::Zero(kScaraParams);
  s.q0 = Vec::Zero(kScaraJoints);
  s.qd0 = Vec::Zero(kScaraJoints);
  return s;
}

void validate(const Scenario& s) {
  const Checker c{s.source_file};
  if (s.name.empty()) c.fail("name", "", "must not be empty");
  const auto& a = s.arm;
  c.positive("arm.l1", a.l1);
  c.positive("arm.l2", a.l2);
  c.positive("arm.m1", a.m1);
  c.positive("arm.m2", a.m2);
  c.positive("arm.I1", a.I1);
  c.positive("arm.I2", a.I2);
  c.non_negative("arm.c_cm1", a.c_cm1);
  c.non_negative("arm.c_cm2", a.c_cm2);
  c.non_negative("arm.c_l1", a.c_l1);
  c.non_negative("arm.c_l2", a.c_l2);

  c.non_negative("payload.mass", s.payload.mass);
  c.non_negative("payload.t_start", s.payload.t_start);
  c.finite("payload.t_end", s.payload.t_end);
  if (s.payload.t_end < s.payload.t_start)
    c.fail("payload.t_end", fmt_double(s.payload.t_end),
           "must be >= payload.t_start (" + fmt_double(s.payload.t_start) + ")");

  const auto& t = s.trajectory;
  c.finite("trajectory.amplitude", t.amplitude);
  c.positive("trajectory.move_time", t.move_time);
  c.non_negative("trajectory.dwell_time", t.dwell_time);
  c.non_negative("trajectory.frequency", t.frequency);
  c.finite("trajectory.phase", t.phase);
  c.finite("trajectory.offset", t.offset);

  const std::pair<const char*, const plant::Sinusoid*> dist[] = {
      {"disturbances.d_p", &s.disturbances.d_p},
      {"disturbances.d_v", &s.disturbances.d_v},
      {"disturbances.d_q", &s.disturbances.d_q}};
  for (const auto& [k, d] : dist) {
    c.non_negative(std::string(k) + ".amplitude", d->amplitude);
    c.non_negative(std::string(k) + ".frequency_hz", d->frequency_hz);
    c.finite(std::string(k) + ".phase", d->phase);
  }

  c.positive("controller.gains.sigma_v", s.gains.sigma_v);
  c.positive("controller.gains.sigma_p", s.gains.sigma_p);
  c.non_negative("controller.gains.sigma_n", s.gains.sigma_n);
  c.positive("controller.gains.lambda_p", s.gains.lambda_p);
  c.length("controller.K", s.gains.K_diag, kScaraParams);
  for (int i = 0; i < kScaraParams; ++i)
    c.positive("controller.K[" + std::to_string(i) + "]", s.gains.K_diag(i));
  c.length("controller.theta_hat0", s.theta_hat0, kScaraParams);
  for (int i = 0; i < kScaraParams; ++i)
    c.finite("controller.theta_hat0[" + std::to_string(i) + "]", s.theta_hat0(i));
  if (s.fixed_theta == FixedTheta::Explicit) {
    c.length("controller.theta_fixed", s.theta_fixed_explicit, kScaraParams);
    for (int i = 0; i < kScaraParams; ++i)
      c.finite("controller.theta_fixed[" + std::to_string(i) + "]", s.theta_fixed_explicit(i));
  }

  c.positive("timing.duration", s.duration);
  c.positive("timing.control_period", s.control_period);
  c.positive("timing.plant_substep", s.plant_substep);
  c.positive("timing.record_period", s.record_period);
  if (!is_multiple(s.control_period, s.plant_substep, nullptr))
    c.fail("timing.plant_substep", fmt_double(s.plant_substep),
           "must divide timing.control_period (" + fmt_double(s.control_period) +
               ") a whole number of times");
  if (!is_multiple(s.record_period, s.control_period, nullptr))
    c.fail("timing.record_period", fmt_double(s.record_period),
           "must be a whole multiple of timing.control_period (" + fmt_double(s.control_period) +
               ")");
  if (s.record_period > kMaxRecordPeriod * (1 + 1e-12))
    c.fail("timing.record_period", fmt_double(s.record_period), "must be <= 0.01 s");
  const double steps = s.duration / s.control_period;
  if (steps < 1.0 - 1e-9)
    c.fail("timing.duration", fmt_double(s.duration), "shorter than one control period");
  if (steps > static_cast<double>(kMaxSteps))
    c.fail("timing.duration", fmt_double(s.duration),
           "more than " + std::to_string(kMaxSteps) + " control periods");

  c.length("initial_state.q", s.q0, kScaraJoints);
  c.length("initial_state.qd", s.qd0, kScaraJoints);
  for (int i = 0; i < kScaraJoints; ++i) {
    c.finite("initial_state.q[" + std::to_string(i) + "]", s.q0(i));
    c.finite("initial_state.qd[" + std::to_string(i) + "]", s.qd0(i));
  }
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& file_label) {
  const Reader rd(file_label);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(file_label, "", "",
                        "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                            std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  Scenario s = default_scenario();
  s.source_file = file_label;
  if (root.IsNull()) throw ScenarioError(file_label, "", "", "empty scenario file");
  rd.check_map(root, "",
               {"name", "description", "arm", "payload", "trajectory", "disturbances", "controller",
                "timing", "initial_state", "seed"});

  // Validation per field happens here too (not only in validate()) so that errors carry the
  // YAML line; validate() below re-checks the cross-field rules.
  auto pos = [&](const YAML::Node& map, const std::string& path, const char* k, double& out) {
    if (auto n = map[k]) {
      out = rd.number(n, Reader::join(path, k));
      if (!(out > 0.0)) rd.fail(Reader::join(path, k), n, "must be > 0");
    }
  };
  auto nonneg = [&](const YAML::Node& map, const std::string& path, const char* k, double& out) {
    if (auto n = map[k]) {
      out = rd.number(n, Reader::join(path, k));
      if (!(out >= 0.0)) rd.fail(Reader::join(path, k), n, "must be >= 0");
    }
  };

  s.name = std::filesystem::path(file_label).stem().string();
  if (auto n = root["name"]) s.name = rd.text(n, "name");
  if (s.name.empty()) s.name = "scenario";
  if (auto n = root["description"]) s.description = rd.text(n, "description");

  if (auto arm = root["arm"]) {
    rd.check_map(arm, "arm", {"l1", "l2", "m1", "m2", "I1", "I2", "c_cm1", "c_cm2", "c_l1", "c_l2", "torque_limit"});
    pos(arm, "arm", "l1", s.arm.l1);
    pos(arm, "arm", "l2", s.arm.l2);
    pos(arm, "arm", "m1", s.arm.m1);
    pos(arm, "arm", "m2", s.arm.m2);
    pos(arm, "arm", "I1", s.arm.I1);
    pos(arm, "arm", "I2", s.arm.I2);
    nonneg(arm, "arm", "c_cm1", s.arm.c_cm1);
    nonneg(arm, "arm", "c_cm2", s.arm.c_cm2);
    nonneg(arm, "arm", "c_l1", s.arm.c_l1);
    nonneg(arm, "arm", "c_l2", s.arm.c_l2);
    // The drives' saturation [N·m]: [] (none) or one limit per joint, each > 0.
    if (auto n = arm["torque_limit"]) {
      s.torque_limit = n.IsSequence() && n.size() == 0 ? Vec(0) : rd.vector<Vec>(n, "arm.torque_limit", kScaraJoints);
      for (int i = 0; i < s.torque_limit.size(); ++i)
        if (!(s.torque_limit(i) > 0.0))
          rd.fail("arm.torque_limit[" + std::to_string(i) + "]", n[static_cast<std::size_t>(i)], "must be > 0 N m");
    }
  }

  if (auto p = root["payload"]) {
    rd.check_map(p, "payload", {"mass", "t_start", "t_end"});
    nonneg(p, "payload", "mass", s.payload.mass);
    nonneg(p, "payload", "t_start", s.payload.t_start);
    nonneg(p, "payload", "t_end", s.payload.t_end);
    if (auto n = p["t_end"]; n && s.payload.t_end < s.payload.t_start)
      rd.fail("payload.t_end", n, "must be >= payload.t_start");
  }

  if (auto tr = root["trajectory"]) {
    rd.check_map(tr, "trajectory",
                 {"kind", "amplitude", "move_time", "dwell_time", "frequency", "phase", "offset"});
    if (auto n = tr["kind"]) {
      const std::string k = rd.text(n, "trajectory.kind");
      using K = trajectory::TrajectorySpec::Kind;
      if (k == "move_dwell") s.trajectory.kind = K::MoveDwell;
      else if (k == "regulation") s.trajectory.kind = K::Regulation;
      else if (k == "sinusoid") s.trajectory.kind = K::Sinusoid;
      else rd.fail("trajectory.kind", n, "must be move_dwell, regulation or sinusoid");
    }
    rd.opt(tr, "trajectory", "amplitude", s.trajectory.amplitude);
    pos(tr, "trajectory", "move_time", s.trajectory.move_time);
    nonneg(tr, "trajectory", "dwell_time", s.trajectory.dwell_time);
    nonneg(tr, "trajectory", "frequency", s.trajectory.frequency);
    rd.opt(tr, "trajectory", "phase", s.trajectory.phase);
    rd.opt(tr, "trajectory", "offset", s.trajectory.offset);
  }

  if (auto d = root["disturbances"]) {
    rd.check_map(d, "disturbances", {"d_p", "d_v", "d_q"});
    std::pair<const char*, plant::Sinusoid*> parts[] = {{"d_p", &s.disturbances.d_p},
                                                         {"d_v", &s.disturbances.d_v},
                                                         {"d_q", &s.disturbances.d_q}};
    for (auto& [k, sin] : parts) {
      if (auto n = d[k]) {
        const std::string path = std::string("disturbances.") + k;
        parse_sinusoid(rd, n, path, *sin);
        nonneg(n, path, "amplitude", sin->amplitude);
        nonneg(n, path, "frequency_hz", sin->frequency_hz);
      }
    }
  }

  if (auto c = root["controller"]) {
    rd.check_map(c, "controller", {"gains", "K", "theta_hat0", "fixed_theta", "theta_fixed"});
    if (auto g = c["gains"]) {
      rd.check_map(g, "controller.gains", {"sigma_v", "sigma_p", "sigma_n", "lambda_p"});
      pos(g, "controller.gains", "sigma_v", s.gains.sigma_v);
      pos(g, "controller.gains", "sigma_p", s.gains.sigma_p);
      nonneg(g, "controller.gains", "sigma_n", s.gains.sigma_n);
      pos(g, "controller.gains", "lambda_p", s.gains.lambda_p);
    }
    if (auto n = c["K"]) {
      s.gains.K_diag = rd.vector<ParamVec>(n, "controller.K", kScaraParams);
      for (int i = 0; i < kScaraParams; ++i)
        if (!(s.gains.K_diag(i) > 0.0))
          rd.fail("controller.K[" + std::to_string(i) + "]", n[static_cast<std::size_t>(i)],
                  "must be > 0");
    }
    if (auto n = c["theta_hat0"])
      s.theta_hat0 = rd.vector<ParamVec>(n, "controller.theta_hat0", kScaraParams);
    if (auto n = c["fixed_theta"]) {
      const std::string f = rd.text(n, "controller.fixed_theta");
      if (f == "initial_true") s.fixed_theta = FixedTheta::InitialTrue;
      else if (f == "final_true") s.fixed_theta = FixedTheta::FinalTrue;
      else if (f == "explicit") s.fixed_theta = FixedTheta::Explicit;
      else rd.fail("controller.fixed_theta", n, "must be initial_true, final_true or explicit");
    }
    if (auto n = c["theta_fixed"]) {
      if (s.fixed_theta != FixedTheta::Explicit)
        rd.fail("controller.theta_fixed", n, "only allowed with controller.fixed_theta: explicit");
      s.theta_fixed_explicit = rd.vector<ParamVec>(n, "controller.theta_fixed", kScaraParams);
    } else if (s.fixed_theta == FixedTheta::Explicit) {
      rd.fail("controller.theta_fixed", YAML::Node(), "required with fixed_theta: explicit");
    }
  }

  if (auto t = root["timing"]) {
    rd.check_map(t, "timing", {"duration", "control_period", "plant_substep", "record_period"});
    pos(t, "timing", "duration", s.duration);
    pos(t, "timing", "control_period", s.control_period);
    pos(t, "timing", "plant_substep", s.plant_substep);
    pos(t, "timing", "record_period", s.record_period);
  }

  if (auto is = root["initial_state"]) {
    rd.check_map(is, "initial_state", {"q", "qd"});
    if (auto n = is["q"]) s.q0 = rd.vector<Vec>(n, "initial_state.q", kScaraJoints);
    if (auto n = is["qd"]) s.qd0 = rd.vector<Vec>(n, "initial_state.qd", kScaraJoints);
  }

  if (auto n = root["seed"]) s.seed = rd.unsigned_int(n, "seed");

  try {
    validate(s);
  } catch (const ScenarioError& e) {
    // A cross-field rule: quote the value as the file wrote it, with its line, when it is there.
    const YAML::Node n = lookup(root, e.key());
    if (n.IsDefined() && !n.IsNull()) rd.fail(e.key(), n, e.reason());
    throw;
  }
  return s;
}

Scenario load_scenario(const std::filesystem::path& file) {
  const std::string label = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw ScenarioError(label, "", "", "no such scenario file");
  if (std::filesystem::is_directory(file, ec))
    throw ScenarioError(label, "", "", "is a directory, not a scenario file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ScenarioError(label, "", "", "cannot open scenario file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), label);
}

namespace {

// The emitter writes scalars as we format them: shortest round-trip text for doubles.
YAML::Emitter& num(YAML::Emitter& e, double v) { return e << fmt_double(v); }

template <typename V>
void emit_vec(YAML::Emitter& e, const V& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < v.size(); ++i) num(e, v(i));
  e << YAML::EndSeq;
}

void kv(YAML::Emitter& e, const char* k, double v) {
  e << YAML::Key << k << YAML::Value;
  num(e, v);
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << s.name;
  e << YAML::Key << "description" << YAML::Value << YAML::DoubleQuoted << s.description;

  e << YAML::Key << "arm" << YAML::Value << YAML::BeginMap;
  kv(e, "l1", s.arm.l1);
  kv(e, "l2", s.arm.l2);
  kv(e, "m1", s.arm.m1);
  kv(e, "m2", s.arm.m2);
  kv(e, "I1", s.arm.I1);
  kv(e, "I2", s.arm.I2);
  kv(e, "c_cm1", s.arm.c_cm1);
  kv(e, "c_cm2", s.arm.c_cm2);
  kv(e, "c_l1", s.arm.c_l1);
  kv(e, "c_l2", s.arm.c_l2);
  e << YAML::Key << "torque_limit" << YAML::Value;
  emit_vec(e, s.torque_limit);
  e << YAML::EndMap;

  e << YAML::Key << "payload" << YAML::Value << YAML::BeginMap;
  kv(e, "mass", s.payload.mass);
  kv(e, "t_start", s.payload.t_start);
  kv(e, "t_end", s.payload.t_end);
  e << YAML::EndMap;

  e << YAML::Key << "trajectory" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "kind" << YAML::Value << kind_name(s.trajectory.kind);
  kv(e, "amplitude", s.trajectory.amplitude);
  kv(e, "move_time", s.trajectory.move_time);
  kv(e, "dwell_time", s.trajectory.dwell_time);
  kv(e, "frequency", s.trajectory.frequency);
  kv(e, "phase", s.trajectory.phase);
  kv(e, "offset", s.trajectory.offset);
  e << YAML::EndMap;

  e << YAML::Key << "disturbances" << YAML::Value << YAML::BeginMap;
  const std::pair<const char*, const plant::Sinusoid*> dist[] = {
      {"d_p", &s.disturbances.d_p}, {"d_v", &s.disturbances.d_v}, {"d_q", &s.disturbances.d_q}};
  for (const auto& [k, d] : dist) {
    e << YAML::Key << k << YAML::Value << YAML::Flow << YAML::BeginMap;
    kv(e, "amplitude", d->amplitude);
    kv(e, "frequency_hz", d->frequency_hz);
    kv(e, "phase", d->phase);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;

  e << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "gains" << YAML::Value << YAML::BeginMap;
  kv(e, "sigma_v", s.gains.sigma_v);
  kv(e, "sigma_p", s.gains.sigma_p);
  kv(e, "sigma_n", s.gains.sigma_n);
  kv(e, "lambda_p", s.gains.lambda_p);
  e << YAML::EndMap;
  e << YAML::Key << "K" << YAML::Value;
  emit_vec(e, s.gains.K_diag);
  e << YAML::Key << "theta_hat0" << YAML::Value;
  emit_vec(e, s.theta_hat0);
  e << YAML::Key << "fixed_theta" << YAML::Value << to_string(s.fixed_theta);
  if (s.fixed_theta == FixedTheta::Explicit) {
    e << YAML::Key << "theta_fixed" << YAML::Value;
    emit_vec(e, s.theta_fixed_explicit);
  }
  e << YAML::EndMap;

  e << YAML::Key << "timing" << YAML::Value << YAML::BeginMap;
  kv(e, "duration", s.duration);
  kv(e, "control_period", s.control_period);
  kv(e, "plant_substep", s.plant_substep);
  kv(e, "record_period", s.record_period);
  e << YAML::EndMap;

  e << YAML::Key << "initial_state" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "q" << YAML::Value;
  emit_vec(e, s.q0);
  e << YAML::Key << "qd" << YAML::Value;
  emit_vec(e, s.qd0);
  e << YAML::EndMap;

  e << YAML::Key << "seed" << YAML::Value << std::to_string(s.seed);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace dcalnet::scenario
