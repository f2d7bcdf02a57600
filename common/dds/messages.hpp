#pragma once
// Vendor-neutral domain structs of every dcalnet topic. These, not the IDL-generated types, are what
// services and control code see; each backend converts to and from its generated types inside.
// One struct per IDL type in idl/ (same field order and meaning).
#include <cstdint>
#include <string>
#include <vector>

#include "core/signals.hpp"

namespace dcalnet::dds {

struct JointStateMsg {
  std::uint32_t robot_id = 0;    ///< key
  std::uint64_t seq = 0;         ///< state sequence number k
  double plant_time = 0.0;       ///< [s]
  std::int64_t send_stamp_ns = 0;  ///< CLOCK_REALTIME at write [ns]
  Vec q, qd;                     ///< measured positions and velocities
};

struct TorqueCommandMsg {
  std::uint32_t robot_id = 0;    ///< key
  std::uint64_t seq = 0;         ///< command sequence number
  std::uint64_t state_seq = 0;   ///< the JointStateMsg.seq it answers
  std::int64_t send_stamp_ns = 0;
  Vec tau;                       ///< [N·m]
  std::string law;               ///< "eccl" | "ecal" | "dccl" | "dcal"
};

/// A chunk of a run's DCAL table; a whole table travels as many chunks, in row order. Keyed by
/// table_id only: the keep-all, transient-local "table" QoS keeps every chunk in that instance's
/// history and DDS delivers one instance's samples in write order, so a late reader gets the
/// table complete and in order. On the wire the rows are flattened (idl/dcalnet.idl); TableRow::t
/// is not sent and is restored as (first_row + i) * row_period.
struct TableChunkMsg {
  std::uint32_t table_id = 0;    ///< key
  std::uint32_t version = 0;
  std::uint32_t first_row = 0;   ///< index of rows[0] in the table
  std::uint32_t total_rows = 0;  ///< rows in the whole table
  double row_period = 1e-3;      ///< [s]
  std::uint16_t n = 0, r = 0;
  std::vector<TableRow> rows;    ///< x_d, ẋ_d, ẍ_d, W_d (n×r row-major on the wire)
};

struct ParamEstimateMsg {
  std::uint32_t robot_id = 0;  ///< key
  std::uint64_t seq = 0;
  double t = 0.0;
  ParamVec theta_hat;
  std::string law;
};

struct PlantTruthMsg {
  std::uint32_t robot_id = 0;  ///< key
  std::uint64_t seq = 0;
  double t = 0.0;
  ParamVec theta;              ///< Θ(t)
  double payload_mass = 0.0;   ///< m_L(t) [kg]
  Vec q, qd;                   ///< true (undisturbed) state
};

struct AdaptationStatusMsg {
  std::uint32_t robot_id = 0;  ///< key
  double t = 0.0;
  double lyapunov_v = 0.0;
  double theta_error_norm = 0.0;  ///< |Θ̃|
  double pe_index = 0.0;          ///< λ_min(∫WᵀW) over the sliding window
  double drift = 0.0;             ///< |ΔΘ̂| over the current dwell
  std::uint32_t alarms = 0;       ///< bitmask of dcalnet alarms
  std::string alarm_text;         ///< human-readable, "" when none
};

struct LinkStatsMsg {
  std::string link;            ///< key, e.g. "state" or "command"
  std::uint64_t delivered = 0, lost = 0, duplicated = 0, reordered = 0;
  double latency_p50_us = 0.0, latency_p90_us = 0.0, latency_p99_us = 0.0, latency_max_us = 0.0;
};

enum class ServiceState : std::uint8_t { Starting, Ready, Running, Stopping, Stopped, Failed };

struct HeartbeatMsg {
  std::string service;         ///< key, e.g. "controller"
  std::int32_t pid = 0;
  ServiceState state = ServiceState::Starting;
  double t = 0.0;              ///< service's notion of time [s]
  std::uint64_t counter = 0;   ///< heartbeats sent
  std::string detail;
};

enum class ExperimentCommand : std::uint8_t { Start, Stop, Abort };

struct ExperimentControlMsg {
  std::uint32_t experiment_id = 0;  ///< key
  ExperimentCommand command = ExperimentCommand::Start;
  std::string scenario;  ///< scenario name or path
  std::string law;
  std::uint64_t seed = 0;
};

}  // namespace dcalnet::dds
