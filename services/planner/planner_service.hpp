#pragma once
// dcalnet-planner — computes the scenario's whole DCAL table before the run and serves it.
//
// @system PlannerService
//   control domain
//     out dcalnet/dcal_table  TableChunkMsg  QoS `table` (reliable, transient-local, keep-all):
//                             ceil(steps / table_chunk_rows) chunks, written once before Ready;
//                             the writer's history keeps them, so a controller that starts or
//                             restarts late still receives every row. table_id = FNV-1a of the
//                             resolved scenario (svc/table_transfer.hpp): a new scenario is a new id.
//     in  dcalnet/experiment_control (ServiceNode)
//   telemetry domain
//     out dcalnet/heartbeat (ServiceNode): Ready once the table is written and a reader matched.
//   parameters: scenario (arm, trajectory, control_period, duration), table_chunk_rows.
// Stays alive serving the table until Stop (or SIGINT/SIGTERM).
#include "experiment/experiment.hpp"
#include "svc/options.hpp"

namespace dcalnet::svc {

class PlannerService {
 public:
  PlannerService(const ServiceOptions& o, const experiment::Experiment& e) : o_(o), e_(e) {}
  int run();

 private:
  ServiceOptions o_;
  experiment::Experiment e_;
};

}  // namespace dcalnet::svc
