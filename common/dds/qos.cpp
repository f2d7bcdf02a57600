// QoS profile loader: strict, every field explicit (see qos.hpp for the format and the mapping).
// The schema is declared once here with the configuration layer (common/config).
#include "dds/qos.hpp"

#include <type_traits>
#include <utility>
#include <vector>

namespace dcalnet::dds {
namespace {

using R = QosProfile::Reliability;
using D = QosProfile::Durability;
using H = QosProfile::History;
using L = QosProfile::Liveliness;

// Durations stay well inside both vendors' representations (Fast DDS: int32 seconds).
constexpr double kMaxDurationS = 1e6;
constexpr const char* kWhyDuration = "Fast DDS holds durations in int32 seconds; 11 days is no QoS deadline.";
constexpr long kMaxLimit = 100'000'000;
constexpr const char* kWhyLimit = "1e8 samples is gigabytes of history: a typo, not a limit.";

struct QosFile {
  std::map<std::string, QosProfile> profiles;
};

// The consistency rules a vendor would enforce with INCONSISTENT_POLICY.
template <class Fail>
void check_consistency(const QosProfile& p, Fail&& fail) {
  auto n = [](int v) { return std::to_string(v); };
  if (p.history == H::KeepLast && p.max_samples_per_instance != -1 &&
      p.history_depth > p.max_samples_per_instance)
    fail("history_depth", n(p.history_depth),
         "exceeds max_samples_per_instance (" + n(p.max_samples_per_instance) + ")");
  if (p.max_samples != -1 && p.max_samples_per_instance != -1 &&
      p.max_samples_per_instance > p.max_samples)
    fail("max_samples_per_instance", n(p.max_samples_per_instance),
         "exceeds max_samples (" + n(p.max_samples) + ")");
  // Fast DDS (check_allocation_consistency): a finite max_samples needs finite per-instance and
  // instance limits whose product it covers.
  if (p.max_samples != -1) {
    if (p.max_instances == -1 || p.max_samples_per_instance == -1)
      fail("max_samples", n(p.max_samples), "is finite but max_instances or max_samples_per_instance is -1");
    if (static_cast<long long>(p.max_samples) <
        static_cast<long long>(p.max_instances) * p.max_samples_per_instance)
      fail("max_samples", n(p.max_samples),
           "is less than max_instances x max_samples_per_instance (" + n(p.max_instances) + " x " +
               n(p.max_samples_per_instance) + ")");
  }
  for (auto [key, v] : {std::pair{"max_samples", p.max_samples}, {"max_instances", p.max_instances},
                        {"max_samples_per_instance", p.max_samples_per_instance}})
    if (v == 0) fail(key, "0", "0 is not allowed (use -1 for unlimited or a count >= 1)");
}

config::Schema<QosProfile> build_profile_schema() {
  using P = QosProfile;
  config::Schema<P> s("<profile>");
  s.choice("reliability", &P::reliability, {{"best_effort", R::BestEffort}, {"reliable", R::Reliable}}).required();
  s.number("max_blocking_time_s", &P::max_blocking_time_s).unit("s").ge(0).le(kMaxDurationS).why(kWhyDuration)
      .required().doc("Reliable writer's blocking bound (0 = do not block).");
  s.choice("durability", &P::durability, {{"volatile", D::Volatile}, {"transient_local", D::TransientLocal}})
      .required();
  s.choice("history", &P::history, {{"keep_last", H::KeepLast}, {"keep_all", H::KeepAll}}).required();
  s.integer("history_depth", &P::history_depth).ge(1).le(kMaxLimit).why(kWhyLimit).required()
      .doc("keep_last depth (>= 1 for keep_all too).");
  s.number("deadline_s", &P::deadline_s).unit("s").ge(0).le(kMaxDurationS).why(kWhyDuration).required()
      .doc("0 = infinite.");
  s.choice("liveliness", &P::liveliness,
           {{"automatic", L::Automatic}, {"manual_by_participant", L::ManualByParticipant},
            {"manual_by_topic", L::ManualByTopic}})
      .required();
  s.number("liveliness_lease_s", &P::liveliness_lease_s).unit("s").ge(0).le(kMaxDurationS).why(kWhyDuration)
      .required().doc("0 = infinite.");
  s.number("latency_budget_s", &P::latency_budget_s).unit("s").ge(0).le(kMaxDurationS).why(kWhyDuration)
      .required().doc("A hint (0 = none, the DDS default); takes part in matching.");
  s.integer("max_samples", &P::max_samples).ge(-1).le(kMaxLimit).why(kWhyLimit).required().doc("-1 = unlimited, else >= 1.");
  s.integer("max_instances", &P::max_instances).ge(-1).le(kMaxLimit).why(kWhyLimit).required().doc("-1 = unlimited, else >= 1.");
  s.integer("max_samples_per_instance", &P::max_samples_per_instance).ge(-1).le(kMaxLimit).why(kWhyLimit)
      .required().doc("-1 = unlimited, else >= 1.");
  s.check([](const P& p, const config::Check& c) {
    check_consistency(p, [&](const char* key, const std::string& v, const std::string& why) { c.fail(key, v, why); });
  });
  return s;
}

const config::Schema<QosProfile>& profile_schema() {
  static const config::Schema<QosProfile> s = build_profile_schema();
  return s;
}

const config::Schema<QosFile>& file_schema() {
  static const config::Schema<QosFile> s = [] {
    config::Schema<QosFile> f("a QoS file");
    f.map("profiles", &QosFile::profiles, profile_schema())
        .non_empty()
        .name_into(&QosProfile::name)
        .required()
        .doc("Profile name → every one of its fields (nothing is left to a vendor default).");
    return f;
  }();
  return s;
}

}  // namespace

void validate(const QosProfile& p, const std::string& where) {
  try {
    profile_schema().validate(p, config::Context{nullptr, where, {}}, p.name);
  } catch (const config::Error& e) {
    throw QosError(e);
  }
}

std::map<std::string, QosProfile> load_qos_file(const std::filesystem::path& file) {
  QosFile f;
  try {
    config::decode(file_schema(), config::Document::load(file), f);
  } catch (const config::Error& e) {
    throw QosError(e);
  }
  return f.profiles;
}

QosProfile load_qos_profile(const std::filesystem::path& file, const std::string& profile) {
  auto all = load_qos_file(file);
  auto it = all.find(profile);
  if (it == all.end()) {
    std::string list;
    for (const auto& [name, p] : all) list += (list.empty() ? "" : ", ") + name;
    throw QosError(file.string(), 0, "profiles." + profile, std::nullopt, "no such profile (there: " + list + ")");
  }
  return it->second;
}

config::Kind qos_kind() {
  return config::make_kind<QosFile>(
      "qos", "QoS profiles", "`deploy/qos/*.yaml`",
      "Named DDS QoS profiles, every field explicit, mapped identically to Cyclone DDS and Fast DDS "
      "(the mapping table is in `common/dds/qos.hpp`). The loader also rejects the combinations "
      "either vendor would refuse at entity creation.",
      file_schema(), [] { return QosFile{}; }, [](const std::filesystem::path& p) { (void)load_qos_file(p); });
}

}  // namespace dcalnet::dds
