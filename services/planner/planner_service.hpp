#pragma once
// dcalnet-planner — streams the scenario's DCAL table to the controller.
//
// @system PlannerService
//   control domain
//     out dcalnet/dcal_table  TableChunkMsg  QoS `table_window` (reliable, transient-local, keep-last H
//                             chunks of table_chunk_rows rows): chunk i computed when written
//                             (loop/table_stream.hpp), at most H − 2 chunks ahead of the
//                             controller's progress, so the writer's history always holds the
//                             window a late or restarted controller needs (from one chunk behind
//                             the current step to the look-ahead). table_id = FNV-1a of the
//                             resolved scenario (loop/table_transfer.hpp). A keep-all profile:
//                             every chunk before Ready (the whole table at once).
//     in  dcalnet/experiment_control (ServiceNode)
//   telemetry domain
//     in  dcalnet/service_stats ServiceStatsMsg QoS `status`: the controller's section's
//                             progress_row (the row of the state it answered last, or of the one
//                             waiting for its row) is its progress; other experiments' ignored.
//     out dcalnet/heartbeat (ServiceNode): Ready once the first window is written and a reader
//                             matched.
//     out dcalnet/service_stats (ServiceNode): the `planner` section (rows written, look-ahead,
//                             the controller's progress) every second and after the stop.
//   parameters: scenario (arm, trajectory, control_period, duration), table_chunk_rows, the
//     `table_window` QoS profile's history depth.
// Memory: one chunk's rows, whatever the run's length (the history is the writer's, serialized).
// Stays alive serving the table until Stop (or SIGINT/SIGTERM).
#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "loop/table_stream.hpp"
#include "svc/lifecycle.hpp"

namespace dcalnet::svc {

class PlannerService final : public Lifecycle {
 public:
  explicit PlannerService(ServiceNode& node) : node_(node) {}
  ~PlannerService() override { on_shutdown(); }

  void on_configure() override;
  std::string waiting_for() override;
  void on_ready_poll() override { write_ahead(); }
  Update on_update() override;
  void publish_stats() override;
  std::string on_deactivate(bool finished) override;
  void on_shutdown() override;

 private:
  void write_ahead();  ///< chunks up to the look-ahead of the controller's progress

  ServiceNode& node_;
  std::optional<loop::TableSource> source_;
  loop::TableStreamPlan plan_;
  std::unique_ptr<dds::Writer<dds::TableChunkMsg>> writer_;
  std::unique_ptr<dds::Reader<dds::ServiceStatsMsg>> stats_r_;
  std::atomic<std::uint64_t> progress_{0};  ///< rows the controller has reached (its ServiceStats)
  dds::TableChunkMsg chunk_;                ///< reused: one chunk's rows in memory
  std::uint64_t next_chunk_ = 0;
};

}  // namespace dcalnet::svc
