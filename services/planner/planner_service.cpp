#include "planner/planner_service.hpp"

#include <chrono>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace dcalnet::svc {
using namespace dcalnet::loop;  // the services' pure cores (common/loop)
using namespace std::chrono_literals;

void PlannerService::on_configure() {
  const auto& e = node_.experiment();
  const auto t0 = std::chrono::steady_clock::now();
  core_ = std::make_unique<PlannerCore>(e.scenario, e.table_chunk_rows);
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("table {}: {} rows of {}x{} in {:.3f} s, {} chunks of <= {} rows", core_->table_id(),
               core_->table().rows.size(), core_->table().n, core_->table().r, build_s, core_->chunks().size(),
               e.table_chunk_rows);
  writer_ = node_.control().create_writer<dds::TableChunkMsg>("dcalnet/dcal_table", node_.qos("table"));
  writer_->on_event([](const dds::Event& ev) {
    if (ev.kind == dds::Event::Kind::PublicationMatched)
      spdlog::info("table readers matched: {}", ev.count);
    else if (ev.kind == dds::Event::Kind::OfferedIncompatibleQos)
      spdlog::error("table: a reader has incompatible QoS ({})", ev.policy);
  });
  for (const auto& c : core_->chunks())
    if (!writer_->write(c))
      throw std::runtime_error("writing table chunk at row " + std::to_string(c.first_row) + " failed");
  detail_ = "table " + std::to_string(core_->table_id()) + ": " + std::to_string(core_->table().rows.size()) + " rows";
  spdlog::info("table {} written ({} chunks)", core_->table_id(), core_->chunks().size());
  node_.set_detail(detail_);
}

std::string PlannerService::waiting_for() { return writer_->matched_readers() >= 1 ? "" : "a table reader"; }

Lifecycle::Update PlannerService::on_update() {
  node_.sleep_for(100ms);  // the writer's history serves the table
  return Update::Continue;
}

std::string PlannerService::on_deactivate(bool /*finished*/) { return detail_; }

}  // namespace dcalnet::svc
