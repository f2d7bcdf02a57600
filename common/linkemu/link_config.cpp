#include "linkemu/link_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

namespace dcalnet::linkemu {

double LossConfig::stationary_bad() const {
  const double s = p_gb + p_bg;
  return s > 0.0 ? p_gb / s : 0.0;
}

double LossConfig::stationary_loss() const {
  switch (model) {
    case Model::None: return 0.0;
    case Model::Bernoulli: return p;
    case Model::GilbertElliott: {
      const double pb = stationary_bad();
      return (1.0 - pb) * loss_good + pb * loss_bad;
    }
  }
  return 0.0;
}

bool LinkConfig::impaired() const {
  const bool jitters = jitter.distribution != JitterConfig::Distribution::None && jitter.width_s > 0.0;
  return delay_s > 0.0 || jitters || loss.stationary_loss() > 0.0 || duplicate_p > 0.0 || reorder.p > 0.0;
}

namespace {

std::string format_error(const std::string& file, const std::string& link, const std::string& key,
                         const std::string& value, const std::string& what) {
  std::ostringstream os;
  os << file;
  if (!link.empty()) os << ": link '" << link << "'";
  if (!key.empty()) os << ": key '" << key << "'";
  if (!value.empty()) os << ": value '" << value << "'";
  os << ": " << what;
  return os.str();
}

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void check_probability(double v, const std::string& file, const std::string& link, const char* key) {
  if (!(v >= 0.0 && v <= 1.0))  // also rejects NaN
    throw LinkConfigError(file, link, key, num(v), "must be a probability in [0, 1]");
}

void check_delay(double v, const std::string& file, const std::string& link, const char* key) {
  if (!(v >= 0.0) || !std::isfinite(v))
    throw LinkConfigError(file, link, key, num(v), "must be a finite duration >= 0 [s]");
}

/// Context for parsing one link: every error names file and link, and the key path.
struct Ctx {
  const std::string& file;
  const std::string& link;

  [[noreturn]] void fail(const std::string& key, const YAML::Node& n, const std::string& what) const {
    std::string value;
    if (n.IsScalar()) value = n.Scalar();
    else if (n.IsMap()) value = "<map>";
    else if (n.IsSequence()) value = "<sequence>";
    else if (n.IsNull()) value = "<null>";
    std::string where = what;
    if (const auto m = n.Mark(); m.line >= 0) where += " (line " + std::to_string(m.line + 1) + ")";
    throw LinkConfigError(file, link, key, value, where);
  }

  void only_keys(const YAML::Node& map, const std::string& prefix,
                 std::initializer_list<std::string_view> allowed, const std::string& why) const {
    for (const auto& kv : map) {
      const auto k = kv.first.as<std::string>();
      bool ok = false;
      for (const auto a : allowed) ok = ok || k == a;
      if (!ok) {
        std::string list;
        for (const auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(prefix + k, kv.second, "unknown key" + why + " (allowed: " + list + ")");
      }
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

  double probability(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (v < 0.0 || v > 1.0) fail(key, n, "must be a probability in [0, 1]");
    return v;
  }

  double duration(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (v < 0.0) fail(key, n, "must be a duration >= 0 [s]");
    return v;
  }

  std::string word(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a word");
    return n.Scalar();
  }

  const YAML::Node& map(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) fail(key, n, "expected a map");
    return n;
  }
};

JitterConfig parse_jitter(const Ctx& c, const YAML::Node& n) {
  c.map(n, "jitter");
  JitterConfig j;
  const auto d = n["distribution"];
  if (!d) c.fail("jitter.distribution", n, "missing (none | uniform | normal)");
  const auto w = c.word(d, "jitter.distribution");
  if (w == "none") {
    j.distribution = JitterConfig::Distribution::None;
    c.only_keys(n, "jitter.", {"distribution"}, " for distribution 'none'");
    return j;
  }
  if (w == "uniform") j.distribution = JitterConfig::Distribution::Uniform;
  else if (w == "normal") j.distribution = JitterConfig::Distribution::Normal;
  else c.fail("jitter.distribution", d, "expected none | uniform | normal");
  c.only_keys(n, "jitter.", {"distribution", "width_s"}, "");
  const auto ws = n["width_s"];
  if (!ws) c.fail("jitter.width_s", n, "missing (uniform: half-width, normal: std dev) [s]");
  j.width_s = c.duration(ws, "jitter.width_s");
  return j;
}

LossConfig parse_loss(const Ctx& c, const YAML::Node& n) {
  c.map(n, "loss");
  LossConfig l;
  const auto m = n["model"];
  if (!m) c.fail("loss.model", n, "missing (none | bernoulli | gilbert_elliott)");
  const auto w = c.word(m, "loss.model");
  if (w == "none") {
    c.only_keys(n, "loss.", {"model"}, " for model 'none'");
  } else if (w == "bernoulli") {
    l.model = LossConfig::Model::Bernoulli;
    c.only_keys(n, "loss.", {"model", "p"}, " for model 'bernoulli'");
    if (!n["p"]) c.fail("loss.p", n, "missing");
    l.p = c.probability(n["p"], "loss.p");
  } else if (w == "gilbert_elliott") {
    l.model = LossConfig::Model::GilbertElliott;
    c.only_keys(n, "loss.", {"model", "p_gb", "p_bg", "loss_good", "loss_bad"},
                " for model 'gilbert_elliott'");
    if (!n["p_gb"]) c.fail("loss.p_gb", n, "missing");
    if (!n["p_bg"]) c.fail("loss.p_bg", n, "missing");
    l.p_gb = c.probability(n["p_gb"], "loss.p_gb");
    l.p_bg = c.probability(n["p_bg"], "loss.p_bg");
    if (n["loss_good"]) l.loss_good = c.probability(n["loss_good"], "loss.loss_good");
    if (n["loss_bad"]) l.loss_bad = c.probability(n["loss_bad"], "loss.loss_bad");
  } else {
    c.fail("loss.model", m, "expected none | bernoulli | gilbert_elliott");
  }
  return l;
}

LinkConfig parse_link(const Ctx& c, const YAML::Node& n) {
  LinkConfig cfg;
  cfg.name = c.link;
  if (n.IsNull()) return cfg;  // "state:" alone = an unimpaired link
  if (!n.IsMap()) c.fail("", n, "a link must be a map of impairments");
  c.only_keys(n, "", {"delay_s", "jitter", "loss", "duplicate_p", "reorder"}, "");
  if (const auto d = n["delay_s"]) cfg.delay_s = c.duration(d, "delay_s");
  if (const auto j = n["jitter"]) cfg.jitter = parse_jitter(c, j);
  if (const auto l = n["loss"]) cfg.loss = parse_loss(c, l);
  if (const auto d = n["duplicate_p"]) cfg.duplicate_p = c.probability(d, "duplicate_p");
  if (const auto r = n["reorder"]) {
    c.map(r, "reorder");
    c.only_keys(r, "reorder.", {"p", "extra_delay_s"}, "");
    if (const auto p = r["p"]) cfg.reorder.p = c.probability(p, "reorder.p");
    if (const auto e = r["extra_delay_s"]) cfg.reorder.extra_delay_s = c.duration(e, "reorder.extra_delay_s");
    if (cfg.reorder.p > 0.0 && !r["extra_delay_s"])
      c.fail("reorder.extra_delay_s", r, "missing (needed when reorder.p > 0)");
  }
  return cfg;
}

}  // namespace

LinkConfigError::LinkConfigError(std::string file, std::string link, std::string key,
                                 std::string value, const std::string& what)
    : std::runtime_error(format_error(file, link, key, value, what)),
      file_(std::move(file)),
      link_(std::move(link)),
      key_(std::move(key)),
      value_(std::move(value)) {}

void validate(const LinkConfig& c, const std::string& file) {
  const auto& l = c.name;
  check_delay(c.delay_s, file, l, "delay_s");
  check_delay(c.jitter.width_s, file, l, "jitter.width_s");
  check_probability(c.loss.p, file, l, "loss.p");
  check_probability(c.loss.p_gb, file, l, "loss.p_gb");
  check_probability(c.loss.p_bg, file, l, "loss.p_bg");
  check_probability(c.loss.loss_good, file, l, "loss.loss_good");
  check_probability(c.loss.loss_bad, file, l, "loss.loss_bad");
  check_probability(c.duplicate_p, file, l, "duplicate_p");
  check_probability(c.reorder.p, file, l, "reorder.p");
  check_delay(c.reorder.extra_delay_s, file, l, "reorder.extra_delay_s");
}

std::map<std::string, LinkConfig> parse_links(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw LinkConfigError(file, "", "", "", std::string("YAML syntax error: ") + e.what());
  }
  if (!root.IsMap() || root.size() == 0)
    throw LinkConfigError(file, "", "", "", "expected a map of link names to impairments");
  std::map<std::string, LinkConfig> links;
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw LinkConfigError(file, "", "", "", "a link name must be a word");
    const auto name = kv.first.Scalar();
    const Ctx c{file, name};
    auto cfg = parse_link(c, kv.second);
    validate(cfg, file);
    links.emplace(name, std::move(cfg));
  }
  return links;
}

std::map<std::string, LinkConfig> load_links_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw LinkConfigError(file.string(), "", "", "", "cannot open links file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_links(ss.str(), file.string());
}

LinkConfig load_link(const std::filesystem::path& file, const std::string& link) {
  auto links = load_links_file(file);
  const auto it = links.find(link);
  if (it == links.end()) {
    std::string have;
    for (const auto& [k, v] : links) have += (have.empty() ? "" : ", ") + k;
    throw LinkConfigError(file.string(), link, "", "", "no such link in file (has: " + have + ")");
  }
  return it->second;
}

}  // namespace dcalnet::linkemu
