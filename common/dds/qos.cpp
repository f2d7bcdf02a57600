// QoS profile loader: strict, every field explicit (see qos.hpp for the format and the mapping).
#include "dds/qos.hpp"

#include <set>
#include <type_traits>
#include <utility>
#include <vector>

#include "dds/yaml_util.hpp"

namespace dcalnet::dds {
namespace {

using Map = detail::StrictMap<QosError>;
using R = QosProfile::Reliability;
using D = QosProfile::Durability;
using H = QosProfile::History;
using L = QosProfile::Liveliness;

// Durations stay well inside both vendors' representations (Fast DDS: int32 seconds).
constexpr double kMaxDurationS = 1e6;
constexpr long kMaxLimit = 100'000'000;

const std::set<std::string> kKeys{"reliability",      "max_blocking_time_s", "durability",
                                  "history",          "history_depth",       "deadline_s",
                                  "liveliness",       "liveliness_lease_s",  "latency_budget_s",
                                  "max_samples",      "max_instances",       "max_samples_per_instance"};

// '<v>' (built by appending: GCC 12 flags "lit" + std::string&& with a false -Wrestrict).
template <class T>
std::string q(const T& v) {
  std::string s(1, '\'');
  if constexpr (std::is_arithmetic_v<T>) s += std::to_string(v); else s += v;
  s += '\'';
  return s;
}

int limit(const Map& m, const std::string& key) {
  const long v = m.integer(key, -1, kMaxLimit);
  if (v == 0) m.fail(key, "'0' is not allowed (use -1 for unlimited or a count >= 1)");
  return static_cast<int>(v);
}

// The consistency rules a vendor would enforce with INCONSISTENT_POLICY.
template <class Fail>
void check_consistency(const QosProfile& p, Fail&& fail) {
  if (p.history == H::KeepLast && p.max_samples_per_instance != -1 &&
      p.history_depth > p.max_samples_per_instance)
    fail("history_depth", q(p.history_depth) + " exceeds max_samples_per_instance (" +
                              std::to_string(p.max_samples_per_instance) + ")");
  if (p.max_samples != -1 && p.max_samples_per_instance != -1 &&
      p.max_samples_per_instance > p.max_samples)
    fail("max_samples_per_instance", q(p.max_samples_per_instance) + " exceeds max_samples (" +
                                         std::to_string(p.max_samples) + ")");
  // Fast DDS (check_allocation_consistency): a finite max_samples needs finite per-instance and
  // instance limits whose product it covers.
  if (p.max_samples != -1) {
    if (p.max_instances == -1 || p.max_samples_per_instance == -1)
      fail("max_samples", q(p.max_samples) +
                              " is finite but max_instances or max_samples_per_instance is -1");
    if (static_cast<long long>(p.max_samples) <
        static_cast<long long>(p.max_instances) * p.max_samples_per_instance)
      fail("max_samples", q(p.max_samples) + " is less than max_instances x max_samples_per_instance (" +
                              std::to_string(p.max_instances) + " x " +
                              std::to_string(p.max_samples_per_instance) + ")");
  }
}

QosProfile parse_profile(const YAML::Node& node, const std::filesystem::path& file,
                         const std::string& name) {
  const Map m(node, file, "profile '" + name + "'");
  m.reject_unknown(kKeys);
  QosProfile p;
  p.name = name;
  p.reliability = m.choice<R>("reliability", {{"best_effort", R::BestEffort}, {"reliable", R::Reliable}});
  p.max_blocking_time_s = m.number("max_blocking_time_s", 0.0, kMaxDurationS);
  p.durability = m.choice<D>("durability",
                             {{"volatile", D::Volatile}, {"transient_local", D::TransientLocal}});
  p.history = m.choice<H>("history", {{"keep_last", H::KeepLast}, {"keep_all", H::KeepAll}});
  p.history_depth = static_cast<int>(m.integer("history_depth", 1, kMaxLimit));
  p.deadline_s = m.number("deadline_s", 0.0, kMaxDurationS);
  p.liveliness = m.choice<L>("liveliness", {{"automatic", L::Automatic},
                                            {"manual_by_participant", L::ManualByParticipant},
                                            {"manual_by_topic", L::ManualByTopic}});
  p.liveliness_lease_s = m.number("liveliness_lease_s", 0.0, kMaxDurationS);
  p.latency_budget_s = m.number("latency_budget_s", 0.0, kMaxDurationS);
  p.max_samples = limit(m, "max_samples");
  p.max_instances = limit(m, "max_instances");
  p.max_samples_per_instance = limit(m, "max_samples_per_instance");
  check_consistency(p, [&](const std::string& key, const std::string& what) { m.fail(key, what); });
  return p;
}

}  // namespace

void validate(const QosProfile& p, const std::string& where) {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw QosError(where + ": profile " + q(p.name) + ": key " + q(key) + ": " + what);
  };
  auto duration = [&](const char* key, double v) {
    if (!(v >= 0.0 && v <= kMaxDurationS))
      fail(key, q(v) + " is out of range [0, 1e6] s");
  };
  duration("max_blocking_time_s", p.max_blocking_time_s);
  duration("deadline_s", p.deadline_s);
  duration("liveliness_lease_s", p.liveliness_lease_s);
  duration("latency_budget_s", p.latency_budget_s);
  if (p.history_depth < 1) fail("history_depth", q(p.history_depth) + " < 1");
  for (auto [key, v] : {std::pair{"max_samples", p.max_samples}, {"max_instances", p.max_instances},
                        {"max_samples_per_instance", p.max_samples_per_instance}})
    if (v == 0 || v < -1) fail(key, q(v) + " is not -1 or a count >= 1");
  check_consistency(p, fail);
}

std::map<std::string, QosProfile> load_qos_file(const std::filesystem::path& file) {
  const YAML::Node root = detail::load_yaml_file<QosError>(file);
  const Map top(root, file, "top level");
  top.reject_unknown({"profiles"});
  const YAML::Node profiles = top.required("profiles");
  if (!profiles.IsMap() || profiles.size() == 0)
    top.fail("profiles", "must be a non-empty mapping of profile name to fields");
  std::map<std::string, QosProfile> out;
  for (const auto& kv : profiles) {
    const std::string name = kv.first.Scalar();
    if (out.contains(name)) top.fail("profiles", "profile '" + name + "' is defined twice");
    out.emplace(name, parse_profile(kv.second, file, name));
  }
  return out;
}

QosProfile load_qos_profile(const std::filesystem::path& file, const std::string& profile) {
  auto all = load_qos_file(file);
  auto it = all.find(profile);
  if (it == all.end()) {
    std::string list;
    for (const auto& [name, p] : all) list += (list.empty() ? "" : ", ") + name;
    throw QosError(file.string() + ": profile '" + profile + "' not found (profiles: " + list + ")");
  }
  return it->second;
}

}  // namespace dcalnet::dds
