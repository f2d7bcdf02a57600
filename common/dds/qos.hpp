#pragma once
// QoS profiles, every field explicit (no "vendor default"), mapped identically to both vendors.
// Loaded from deploy/qos/*.yaml: a file holds named profiles; an unknown field or value is a
// QosError naming file, profile and key.
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

namespace dcalnet::dds {

struct QosProfile {
  enum class Reliability { BestEffort, Reliable };
  enum class Durability { Volatile, TransientLocal };
  enum class History { KeepLast, KeepAll };
  enum class Liveliness { Automatic, ManualByParticipant, ManualByTopic };

  std::string name;  ///< profile name (e.g. "control_state")
  Reliability reliability = Reliability::Reliable;
  double max_blocking_time_s = 0.1;    ///< reliable writer blocking bound
  Durability durability = Durability::Volatile;
  History history = History::KeepLast;
  int history_depth = 1;               ///< KeepLast only
  double deadline_s = 0.0;             ///< 0 = infinite
  Liveliness liveliness = Liveliness::Automatic;
  double liveliness_lease_s = 0.0;     ///< 0 = infinite
  double latency_budget_s = 0.0;
  int max_samples = -1;                ///< resource limits, -1 = unlimited
  int max_instances = -1;
  int max_samples_per_instance = -1;

  bool operator==(const QosProfile&) const = default;
};

class QosError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// All profiles of a YAML file, by name. Every profile must set every field.
std::map<std::string, QosProfile> load_qos_file(const std::filesystem::path& file);
/// One profile of a file; throws QosError naming file and profile if absent.
QosProfile load_qos_profile(const std::filesystem::path& file, const std::string& profile);

}  // namespace dcalnet::dds
