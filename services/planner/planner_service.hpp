#pragma once
// dcalnet-planner — computes the scenario's whole DCAL table before the run and serves it.
//
// @system PlannerService
//   control domain
//     out dcalnet/dcal_table  TableChunkMsg  QoS `table` (reliable, transient-local, keep-all):
//                             ceil(steps / table_chunk_rows) chunks, written once before Ready;
//                             the writer's history keeps them, so a controller that starts or
//                             restarts late still receives every row. table_id = FNV-1a of the
//                             resolved scenario (loop/table_transfer.hpp): a new scenario is a new id.
//     in  dcalnet/experiment_control (ServiceNode)
//   telemetry domain
//     out dcalnet/heartbeat (ServiceNode): Ready once the table is written and a reader matched.
//   parameters: scenario (arm, trajectory, control_period, duration), table_chunk_rows.
// Stays alive serving the table until Stop (or SIGINT/SIGTERM).
#include <memory>
#include <string>

#include "loop/planner_core.hpp"
#include "svc/lifecycle.hpp"

namespace dcalnet::svc {

class PlannerService final : public Lifecycle {
 public:
  explicit PlannerService(ServiceNode& node) : node_(node) {}
  ~PlannerService() override { on_shutdown(); }

  void on_configure() override;
  std::string waiting_for() override;
  Update on_update() override;
  std::string on_deactivate(bool finished) override;
  void on_shutdown() override { writer_.reset(); }

 private:
  ServiceNode& node_;
  std::unique_ptr<loop::PlannerCore> core_;
  std::unique_ptr<dds::Writer<dds::TableChunkMsg>> writer_;
  std::string detail_;
};

}  // namespace dcalnet::svc
