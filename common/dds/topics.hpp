#pragma once
// The topic table: every dcalnet topic declared once — name, type, QoS profile, domain role.
// Services refer to topics by typed handle (dds::topics::joint_state), tools by the type-erased
// list (all_topics(), find_topic()); no other file spells a topic or profile name.
//
//   auto w = node.control().create_writer(dds::topics::joint_state, node.qos(dds::topics::joint_state));
//   for (const dds::TopicInfo& t : dds::all_topics()) ... t.name, t.type().schema ...
#include <span>
#include <string_view>

#include "dds/messages.hpp"
#include "dds/type_info.hpp"

namespace dcalnet::dds {

/// Which of an experiment's two DDS domains a topic lives on.
enum class DomainRole { Control, Telemetry };
std::string_view to_string(DomainRole d);  ///< "control" | "telemetry"

/// A typed topic handle.
template <class T>
struct Topic {
  using type = T;
  std::string_view name;         ///< DDS topic name
  std::string_view qos_profile;  ///< profile name in the QoS file (deploy/qos/dcalnet.yaml)
  DomainRole domain;
  std::string_view description;
};

/// A topic for tools that know it only at run time.
struct TopicInfo {
  std::string_view name;
  std::string_view qos_profile;
  DomainRole domain;
  std::string_view description;
  const TypeInfo& (*type)();
};

// id, C++ type, topic name, QoS profile, domain, what it carries.
#define DCALNET_DDS_TOPICS(X)                                                                                   \
  X(joint_state, JointStateMsg, "dcalnet/joint_state", "control_state", Control,                              \
    "plant to controller: the measured joint state, one per plant step")                                      \
  X(torque_command, TorqueCommandMsg, "dcalnet/torque_command", "control_command", Control,                   \
    "controller to plant: the torque answering a state")                                                      \
  X(dcal_table, TableChunkMsg, "dcalnet/dcal_table", "table", Control,                                        \
    "planner to controller: the DCAL table in chunks, a window of 32 ahead of the controller (the services: " \
    "profile table_window, keep-last 32, transient-local; `table`, keep-all, is the whole table for tools)")   \
  X(experiment_control, ExperimentControlMsg, "dcalnet/experiment_control", "experiment_control", Control,     \
    "launcher to services: start, stop, abort")                                                               \
  X(param_estimate, ParamEstimateMsg, "dcalnet/param_estimate", "estimate", Telemetry,                        \
    "controller: the parameter estimate at every step")                                                       \
  X(param_estimate_latest, ParamEstimateMsg, "dcalnet/param_estimate_latest", "status", Telemetry,            \
    "monitor: the last estimate, for a restarting controller")                                                \
  X(plant_truth, PlantTruthMsg, "dcalnet/plant_truth", "truth", Telemetry,                                    \
    "plant: true parameters and undisturbed state at every step")                                             \
  X(applied_torque, TorqueCommandMsg, "dcalnet/applied_torque", "truth", Telemetry,                           \
    "plant: the torque it applied at every step")                                                             \
  X(adaptation_status, AdaptationStatusMsg, "dcalnet/adaptation_status", "status", Telemetry,                 \
    "monitor: Lyapunov function, parameter error, excitation, alarms")                                        \
  X(link_stats, LinkStatsMsg, "dcalnet/link_stats", "telemetry", Telemetry,                                   \
    "receivers: delivered, lost, reordered samples and latency per link")                                     \
  X(heartbeat, HeartbeatMsg, "dcalnet/heartbeat", "heartbeat", Telemetry,                                     \
    "every service: its lifecycle state")                                                                     \
  X(service_stats, ServiceStatsMsg, "dcalnet/service_stats", "status", Telemetry,                             \
    "every service: its run counters, one typed section per service")

namespace topics {
#define DCALNET_DDS_TOPIC_HANDLE(id, T, name, qos, domain, what) \
  inline constexpr Topic<T> id{name, qos, DomainRole::domain, what};
DCALNET_DDS_TOPICS(DCALNET_DDS_TOPIC_HANDLE)
#undef DCALNET_DDS_TOPIC_HANDLE
}  // namespace topics

/// Every topic of the table, in table order.
std::span<const TopicInfo> all_topics();
/// The topic of this DDS name, or nullptr.
const TopicInfo* find_topic(std::string_view name);
/// The table entry of a typed handle.
template <class T>
const TopicInfo& info(const Topic<T>& t) {
  return *find_topic(t.name);
}

}  // namespace dcalnet::dds
