#include "study/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "scenario/scenario.hpp"

#ifndef DCALNET_VERSION
#error "DCALNET_VERSION must be defined (the project version: part of every cache key)"
#endif

namespace dcalnet::study {

namespace {

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

struct Reader {
  std::string file;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& value,
                         const std::string& why) const {
    const int line = n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
    throw SweepError(file + (line ? ":" + std::to_string(line) : std::string()) + ": " + key + " = '" + value +
                     "': " + why);
  }
  static std::string text(const YAML::Node& n) {
    if (!n.IsDefined() || n.IsNull()) return "";
    if (n.IsScalar()) return n.Scalar();
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }
  void only(const YAML::Node& map, const std::string& where, std::set<std::string> keys) const {
    if (!map.IsMap()) fail(map, where, text(map), "must be a map");
    for (const auto& kv : map) {
      const std::string k = kv.first.Scalar();
      if (!keys.count(k)) {
        std::string list;
        for (const auto& x : keys) list += (list.empty() ? "" : ", ") + x;
        fail(kv.first, where.empty() ? k : where + "." + k, text(kv.second), "unknown key (known: " + list + ")");
      }
    }
  }
  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, text(n), "must be a number");
    try {
      std::size_t used = 0;
      const double v = std::stod(n.Scalar(), &used);
      if (used != n.Scalar().size() || !std::isfinite(v)) throw std::invalid_argument("x");
      return v;
    } catch (const std::exception&) {
      fail(n, key, n.Scalar(), "must be a finite number");
    }
  }
  int integer(const YAML::Node& n, const std::string& key, int lo, int hi) const {
    const double v = number(n, key);
    if (v != std::floor(v) || v < lo || v > hi)
      fail(n, key, n.Scalar(), "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(v);
  }
  template <typename F>
  void list(const YAML::Node& n, const std::string& key, F each) const {
    if (!n.IsSequence()) fail(n, key, text(n), "must be a list");
    if (n.size() == 0) fail(n, key, "[]", "an empty grid: give at least one value");
    for (std::size_t i = 0; i < n.size(); ++i) each(n[i], key + "[" + std::to_string(i) + "]");
  }
};

void set_dotted(YAML::Node root, const std::string& path, const YAML::Node& value) {
  std::size_t start = 0;
  YAML::Node cur = root;
  for (;;) {
    const auto dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (dot == std::string::npos) {
      cur[part] = value;
      return;
    }
    if (!cur[part].IsMap()) cur[part] = YAML::Node(YAML::NodeType::Map);
    cur.reset(cur[part]);
    start = dot + 1;
  }
}

}  // namespace

Sweep parse_sweep(const std::string& yaml_text, const std::filesystem::path& file_label) {
  const Reader rd{file_label.string()};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw SweepError(file_label.string() + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  if (!root.IsMap()) throw SweepError(file_label.string() + ": a sweep file is a map (cases, laws, grid, ...)");
  rd.only(root, "", {"name", "description", "cases", "laws", "seeds", "grid", "axes", "base", "criteria",
                     "margins", "validate"});
  Sweep s;
  s.file = std::filesystem::absolute(file_label);
  s.name = root["name"] ? root["name"].Scalar() : file_label.stem().string();
  if (root["description"]) s.description = root["description"].Scalar();
  const auto dir = s.file.parent_path();

  if (!root["cases"]) rd.fail(root, "cases", "", "required: the scenarios to sweep");
  rd.list(root["cases"], "cases", [&](const YAML::Node& c, const std::string& key) {
    rd.only(c, key, {"scenario", "duration"});
    if (!c["scenario"]) rd.fail(c, key + ".scenario", "", "required");
    CaseSpec cs;
    cs.scenario_file = std::filesystem::absolute(dir / c["scenario"].Scalar()).lexically_normal();
    if (c["duration"]) {
      cs.duration = rd.number(c["duration"], key + ".duration");
      if (!(cs.duration > 0.0)) rd.fail(c["duration"], key + ".duration", c["duration"].Scalar(), "must be > 0 s");
    }
    try {
      auto sc = scenario::load_scenario(cs.scenario_file);
      cs.name = sc.name;
    } catch (const std::exception& e) {
      rd.fail(c["scenario"], key + ".scenario", c["scenario"].Scalar(), e.what());
    }
    for (const auto& other : s.cases)
      if (other.name == cs.name) rd.fail(c, key + ".scenario", c["scenario"].Scalar(), "a second case named " + cs.name);
    s.cases.push_back(cs);
  });
  if (!root["laws"]) rd.fail(root, "laws", "", "required: any of ecal, dcal, eccl, dccl");
  rd.list(root["laws"], "laws", [&](const YAML::Node& n, const std::string& key) {
    const auto k = control::law_from_string(n.Scalar());
    if (!n.IsScalar() || !k) rd.fail(n, key, Reader::text(n), "must be one of ecal, dcal, eccl, dccl");
    for (auto l : s.laws)
      if (l == *k) rd.fail(n, key, n.Scalar(), "listed twice");
    s.laws.push_back(*k);
  });
  if (root["seeds"]) s.seeds = rd.integer(root["seeds"], "seeds", 1, 1000);

  if (const auto g = root["grid"]) {
    rd.only(g, "grid", {"delay_steps", "delay_split", "jitter_steps", "loss", "burst_len"});
    if (g["delay_steps"]) {
      s.delay_steps.clear();
      rd.list(g["delay_steps"], "grid.delay_steps", [&](const YAML::Node& n, const std::string& key) {
        const double v = rd.number(n, key);
        if (v < 0) rd.fail(n, key, n.Scalar(), "a negative delay");
        // The plant queues at most 64 pending commands (CommandArbiter::kMaxPending).
        s.delay_steps.push_back(rd.integer(n, key, 0, 60));
      });
    }
    if (g["delay_split"]) {
      s.delay_split = rd.number(g["delay_split"], "grid.delay_split");
      if (s.delay_split < 0 || s.delay_split > 1)
        rd.fail(g["delay_split"], "grid.delay_split", g["delay_split"].Scalar(), "must be in [0, 1]");
    }
    auto doubles = [&](const char* k, std::vector<double>& out, double lo, double hi, const char* why) {
      if (!g[k]) return;
      out.clear();
      rd.list(g[k], std::string("grid.") + k, [&](const YAML::Node& n, const std::string& key) {
        const double v = rd.number(n, key);
        if (v < lo || v > hi) rd.fail(n, key, n.Scalar(), why);
        out.push_back(v);
      });
    };
    doubles("jitter_steps", s.jitter_steps, 0.0, 60.0, "must be in [0, 60] periods (a negative jitter is no jitter)");
    doubles("loss", s.loss, 0.0, 1.0, "a loss rate must be in [0, 1]");
    doubles("burst_len", s.burst_len, 1.0, 1e6, "a mean burst length is >= 1 sample");
  }
  if (const auto a = root["axes"]) {
    if (!a.IsMap()) rd.fail(a, "axes", Reader::text(a), "must be a map: dotted key -> list of values");
    for (const auto& kv : a) {
      const std::string key = "axes." + kv.first.Scalar();
      std::vector<std::string> vals;
      rd.list(kv.second, key, [&](const YAML::Node& n, const std::string&) { vals.push_back(Reader::text(n)); });
      s.axes.emplace_back(kv.first.Scalar(), vals);
    }
  }
  if (const auto b = root["base"]) {
    rd.only(b, "base", {"plant", "controller", "monitor", "robot_id"});
    YAML::Emitter e;
    e << b;
    s.base_yaml = e.c_str();
  }
  if (const auto c = root["criteria"]) {
    rd.only(c, "criteria", {"tracks_max_e", "drift_max_rel"});
    if (c["tracks_max_e"]) s.criteria.tracks_max_e = rd.number(c["tracks_max_e"], "criteria.tracks_max_e");
    if (c["drift_max_rel"]) s.criteria.drift_max_rel = rd.number(c["drift_max_rel"], "criteria.drift_max_rel");
    if (!(s.criteria.tracks_max_e > 0))
      rd.fail(c["tracks_max_e"], "criteria.tracks_max_e", Reader::text(c["tracks_max_e"]), "must be > 0 rad");
    if (!(s.criteria.drift_max_rel > 0))
      rd.fail(c["drift_max_rel"], "criteria.drift_max_rel", Reader::text(c["drift_max_rel"]), "must be > 0");
  }
  if (const auto m = root["margins"]) {
    rd.only(m, "margins", {"delay_resolution_steps", "loss_resolution"});
    if (m["delay_resolution_steps"])
      s.delay_resolution_steps = rd.integer(m["delay_resolution_steps"], "margins.delay_resolution_steps", 1, 60);
    if (m["loss_resolution"]) {
      s.loss_resolution = rd.number(m["loss_resolution"], "margins.loss_resolution");
      if (!(s.loss_resolution > 0 && s.loss_resolution < 1))
        rd.fail(m["loss_resolution"], "margins.loss_resolution", m["loss_resolution"].Scalar(), "must be in (0, 1)");
    }
  }
  if (const auto v = root["validate"]) {
    rd.list(v, "validate", [&](const YAML::Node& n, const std::string& key) {
      rd.only(n, key, {"case", "law", "delay_steps", "jitter_steps", "loss", "burst_len", "seed"});
      ValidatePoint p;
      if (!n["case"] || !n["law"]) rd.fail(n, key, Reader::text(n), "needs case and law");
      p.case_name = n["case"].Scalar();
      bool known = false;
      for (const auto& c : s.cases) known = known || c.name == p.case_name;
      if (!known) rd.fail(n["case"], key + ".case", p.case_name, "not one of the sweep's cases");
      const auto law = control::law_from_string(n["law"].Scalar());
      if (!law) rd.fail(n["law"], key + ".law", n["law"].Scalar(), "must be one of ecal, dcal, eccl, dccl");
      p.law = *law;
      if (n["delay_steps"]) p.link.delay_steps = rd.integer(n["delay_steps"], key + ".delay_steps", 0, 60);
      if (n["jitter_steps"]) p.link.jitter_steps = rd.number(n["jitter_steps"], key + ".jitter_steps");
      if (n["loss"]) p.link.loss = rd.number(n["loss"], key + ".loss");
      if (p.link.loss < 0 || p.link.loss > 1) rd.fail(n["loss"], key + ".loss", n["loss"].Scalar(), "must be in [0, 1]");
      if (n["burst_len"]) p.link.burst_len = rd.number(n["burst_len"], key + ".burst_len");
      if (p.link.burst_len < 1)
        rd.fail(n["burst_len"], key + ".burst_len", n["burst_len"].Scalar(), "a mean burst length is >= 1");
      if (n["seed"]) p.seed = static_cast<std::uint64_t>(rd.integer(n["seed"], key + ".seed", 1, 1000000));
      s.validate.push_back(p);
    });
  }
  // Every case with every axis combination must make a valid experiment: fail now, not mid-study.
  for (std::size_t c = 0; c < s.cases.size(); ++c) {
    Point p;
    p.case_index = c;
    p.law = s.laws.front();
    for (std::size_t a = 0; a < s.axes.size(); ++a) {
      for (const auto& v : s.axes[a].second) {
        p.axis_values.assign(s.axes.size(), "");
        for (std::size_t b = 0; b < s.axes.size(); ++b) p.axis_values[b] = s.axes[b].second.front();
        p.axis_values[a] = v;
        point_experiment(s, p);
      }
    }
    if (s.axes.empty()) point_experiment(s, p);
  }
  // A delay the plant ages out would measure its stale-command rejection, not the loop.
  {
    Point p;
    p.law = s.laws.front();
    for (const auto& a : s.axes) p.axis_values.push_back(a.second.front());
    const auto e = point_experiment(s, p);
    const double worst = *std::max_element(s.delay_steps.begin(), s.delay_steps.end()) +
                         2.0 * *std::max_element(s.jitter_steps.begin(), s.jitter_steps.end());
    if (worst > e.plant.max_command_age_steps)
      throw SweepError(s.file.string() + ": grid.delay_steps = '" + std::to_string(static_cast<int>(worst)) +
                       " (with jitter)': exceeds plant.max_command_age_steps = " +
                       std::to_string(e.plant.max_command_age_steps) +
                       " (every such command would be rejected as stale); raise it under base: plant:");
  }
  return s;
}

Sweep load_sweep(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw SweepError(file.string() + ": cannot read the sweep file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_sweep(ss.str(), file);
}

std::vector<Point> grid_points(const Sweep& s) {
  std::vector<Point> out;
  std::vector<std::size_t> idx(s.axes.size(), 0);
  std::size_t combos = 1;
  for (const auto& a : s.axes) combos *= a.second.size();
  for (std::size_t c = 0; c < s.cases.size(); ++c)
    for (const auto law : s.laws)
      for (std::size_t combo = 0; combo < combos; ++combo) {
        std::vector<std::string> vals(s.axes.size());
        std::size_t rest = combo;
        for (std::size_t a = s.axes.size(); a-- > 0;) {
          vals[a] = s.axes[a].second[rest % s.axes[a].second.size()];
          rest /= s.axes[a].second.size();
        }
        for (int d : s.delay_steps)
          for (double j : s.jitter_steps)
            for (double l : s.loss)
              for (double b : s.burst_len)
                for (int seed = 1; seed <= s.seeds; ++seed)
                  out.push_back({c, law, {d, j, l, b}, vals, static_cast<std::uint64_t>(seed)});
      }
  return out;
}

linkemu::LinkConfig link_config(const LinkPoint& p, double period, double split, bool state_link) {
  linkemu::LinkConfig c;
  c.name = state_link ? "state" : "command";
  const int ds = static_cast<int>(std::floor(split * p.delay_steps + 0.5));
  const int steps = state_link ? ds : p.delay_steps - ds;
  c.delay_s = steps * period;
  if (p.jitter_steps > 0) {
    c.jitter.distribution = linkemu::JitterConfig::Distribution::Uniform;
    c.jitter.width_s = p.jitter_steps * period;
  }
  if (p.loss > 0) {
    if (p.burst_len <= 1.0) {
      c.loss.model = linkemu::LossConfig::Model::Bernoulli;
      c.loss.p = p.loss;
    } else {
      // Gilbert–Elliott with every bad-state sample lost: P(bad) = p_gb / (p_gb + p_bg) = loss,
      // mean burst = 1 / p_bg = burst_len.
      c.loss.model = linkemu::LossConfig::Model::GilbertElliott;
      c.loss.p_bg = 1.0 / p.burst_len;
      c.loss.p_gb = p.loss >= 1.0 ? 1.0 : std::min(1.0, p.loss * c.loss.p_bg / (1.0 - p.loss));
      c.loss.loss_good = 0.0;
      c.loss.loss_bad = 1.0;
    }
  }
  linkemu::validate(c, "sweep grid point");
  return c;
}

experiment::Experiment point_experiment(const Sweep& s, const Point& p) {
  const CaseSpec& cs = s.cases.at(p.case_index);
  scenario::Scenario sc = scenario::load_scenario(cs.scenario_file);
  if (cs.duration > 0.0) sc.duration = cs.duration;
  YAML::Node doc(YAML::NodeType::Map);
  doc["name"] = sc.name + "-" + std::string(control::to_string(p.law));
  doc["scenario"] = YAML::Load(scenario::to_yaml(sc));
  doc["law"] = std::string(control::to_string(p.law));
  doc["mode"] = "lockstep";
  doc["seed"] = p.seed;
  if (!s.base_yaml.empty()) {
    const YAML::Node b = YAML::Load(s.base_yaml);
    for (const auto& kv : b) doc[kv.first.Scalar()] = kv.second;
  }
  for (std::size_t a = 0; a < s.axes.size(); ++a) set_dotted(doc, s.axes[a].first, YAML::Load(p.axis_values.at(a)));
  YAML::Emitter em;
  em << doc;
  try {
    auto e = experiment::parse_experiment(em.c_str(), s.file);
    e.scenario.source_file = cs.scenario_file.string();
    return e;
  } catch (const std::exception& err) {
    std::string axes;
    for (std::size_t a = 0; a < s.axes.size(); ++a)
      axes += (axes.empty() ? "" : ", ") + s.axes[a].first + " = '" + p.axis_values[a] + "'";
    throw SweepError(s.file.string() + ": case " + cs.name + (axes.empty() ? "" : " with axes " + axes) +
                     " does not make a valid experiment: " + err.what());
  }
}

std::string determinant(const Sweep& s, const Point& p, const experiment::Experiment& e) {
  // The resolved experiment without what cannot change an in-process result (paths of QoS and
  // transport profiles, names, where files came from).
  experiment::Experiment c = e;
  c.name = "point";
  c.source_file.clear();
  c.scenario.source_file.clear();
  c.scenario_file.clear();
  c.qos_file.clear();
  c.transport_file.clear();
  c.links_file.clear();
  if (!p.link.random()) c.seed = 0;  // a deterministic link makes the seed irrelevant (below)
  const double T = e.scenario.control_period;
  std::ostringstream o;
  o << "dcalnet study point\nversion: " << DCALNET_VERSION << "\n";
  o << experiment::to_yaml(c) << "\n";
  for (bool st : {true, false}) {
    const auto l = link_config(p.link, T, s.delay_split, st);
    o << "link " << l.name << ": delay_s " << num(l.delay_s) << " jitter " << static_cast<int>(l.jitter.distribution)
      << " " << num(l.jitter.width_s) << " loss " << static_cast<int>(l.loss.model) << " " << num(l.loss.p) << " "
      << num(l.loss.p_gb) << " " << num(l.loss.p_bg) << " " << num(l.loss.loss_good) << " "
      << num(l.loss.loss_bad) << "\n";
  }
  // A deterministic link makes the seed irrelevant: seeds of such a point share one result.
  o << "seed: " << (p.link.random() ? std::to_string(p.seed) : std::string("-")) << "\n";
  return o.str();
}

std::string label(const Sweep& s, const Point& p) {
  std::ostringstream o;
  o << s.cases.at(p.case_index).name << "/" << control::to_string(p.law) << " d=" << p.link.delay_steps
    << " j=" << num(p.link.jitter_steps) << " loss=" << num(p.link.loss) << " burst=" << num(p.link.burst_len)
    << " seed=" << p.seed;
  for (std::size_t a = 0; a < s.axes.size(); ++a) o << " " << s.axes[a].first << "=" << p.axis_values[a];
  return o.str();
}

}  // namespace dcalnet::study
