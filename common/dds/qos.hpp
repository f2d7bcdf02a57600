#pragma once
// QoS profiles, every field explicit (no "vendor default"), mapped identically to both vendors.
// Loaded from deploy/qos/*.yaml through the configuration layer (common/config; schema in qos.cpp,
// reference in docs/CONFIG.md): a file holds named profiles; an unknown field or bad value is a
// QosError "file:line: profiles.<name>.<key> = 'value': reason".
//
// File format (deploy/qos/dcalnet.yaml is the system's file):
//   profiles:
//     control_state:
//       reliability: reliable          # best_effort | reliable
//       max_blocking_time_s: 0.01
//       durability: volatile           # volatile | transient_local
//       history: keep_last             # keep_last | keep_all
//       history_depth: 1
//       deadline_s: 0.005
//       liveliness: automatic          # automatic | manual_by_participant | manual_by_topic
//       liveliness_lease_s: 0
//       latency_budget_s: 0
//       max_samples: -1
//       max_instances: -1
//       max_samples_per_instance: -1
// Every profile sets all twelve keys; nothing else is accepted.
//
// Mapping to the vendors (both backends apply exactly this; effective_qos() inverts it):
//   field                 | value here           | Cyclone (dds_qset_*)            | Fast DDS 2.9
//   ----------------------|----------------------|---------------------------------|--------------------------------
//   reliability           | BestEffort/Reliable  | DDS_RELIABILITY_BEST_EFFORT/    | BEST_EFFORT_/RELIABLE_
//                         |                      |   _RELIABLE                     |   RELIABILITY_QOS
//   max_blocking_time_s   | seconds ≥ 0, finite  | reliability max_blocking_time   | reliability().max_blocking_time
//                         | (0 = do not block)   |   (set for best-effort too)     |   (set for best-effort too)
//   durability            | Volatile/TransLocal  | DDS_DURABILITY_VOLATILE/        | VOLATILE_/TRANSIENT_LOCAL_
//                         |                      |   _TRANSIENT_LOCAL              |   DURABILITY_QOS
//   history, depth        | KeepLast n/KeepAll   | DDS_HISTORY_KEEP_LAST/_KEEP_ALL,| KEEP_LAST_/KEEP_ALL_HISTORY_QOS,
//                         | depth ≥ 1 always     |   depth passed as is            |   depth as is
//   deadline_s            | 0 = infinite         | DDS_INFINITY                    | c_TimeInfinite
//   liveliness            | Automatic/Manual...  | DDS_LIVELINESS_AUTOMATIC/       | AUTOMATIC_/MANUAL_BY_PARTICIPANT_/
//                         |                      |   _MANUAL_BY_PARTICIPANT/_TOPIC |   MANUAL_BY_TOPIC_LIVELINESS_QOS
//   liveliness_lease_s    | 0 = infinite         | DDS_INFINITY                    | c_TimeInfinite
//   latency_budget_s      | seconds ≥ 0          | duration as is (0 = none, the   | duration as is (0 = none)
//                         | (0 = no budget)      |   DDS default; NOT infinite)    |
//   max_samples,          | −1 = unlimited,      | DDS_LENGTH_UNLIMITED (−1)       | LENGTH_UNLIMITED (−1); read back
//   max_instances,        | else ≥ 1             |                                 |   any value ≤ 0 as −1
//   max_samples_per_inst. |                      |                                 |
//   name                  | profile name         | not a DDS policy: effective_qos() returns the name it was created with
//   (Cyclone only)        | durability_service   | history and limits mirrored into dds_qset_durability_service, since
//                         |                      | Cyclone retains that much for transient-local late joiners (Fast DDS
//                         |                      | retains the writer history itself)
// Durations are rounded to whole nanoseconds; a read-back duration of infinity maps to 0 where 0
// means infinite. Policies not listed keep the DDS-spec defaults, which both vendors share
// (shared ownership, by-reception-timestamp destination order); Fast DDS additionally turns
// DataSharing off (ENVIRONMENT.md pitfall 6). Latency budget is a hint only (neither vendor delays
// for it) and 0 keeps the DDS default; it still takes part in matching (offered ≤ requested).
//
// The loader also rejects what either vendor would refuse at entity creation (INCONSISTENT_POLICY):
// keep_last with history_depth > max_samples_per_instance, max_samples_per_instance > max_samples
// (Cyclone); a finite max_samples with an unlimited max_instances or max_samples_per_instance, or
// below max_instances × max_samples_per_instance (Fast DDS).
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include "config/config.hpp"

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
  double latency_budget_s = 0.0;       ///< 0 = no budget (the DDS default)
  int max_samples = -1;                ///< resource limits, -1 = unlimited
  int max_instances = -1;
  int max_samples_per_instance = -1;

  bool operator==(const QosProfile&) const = default;
};

class QosError : public config::Error {
 public:
  using config::Error::Error;
  explicit QosError(const config::Error& e) : config::Error(e) {}
};

/// All profiles of a YAML file, by name. Every profile must set every field.
std::map<std::string, QosProfile> load_qos_file(const std::filesystem::path& file);
/// One profile of a file; throws QosError naming file and profile if absent.
QosProfile load_qos_profile(const std::filesystem::path& file, const std::string& profile);

/// Throws QosError (naming `where` and the key) if p breaks a rule of the loader above; the
/// backends call it before creating an entity from a profile built in code.
void validate(const QosProfile& p, const std::string& where = "QosProfile");

/// `dcalnet check` and docs/CONFIG.md: the QoS kind of file.
config::Kind qos_kind();

}  // namespace dcalnet::dds
