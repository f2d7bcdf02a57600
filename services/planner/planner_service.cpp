#include "planner/planner_service.hpp"

#include <chrono>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace dcalnet::svc {
using namespace dcalnet::loop;  // the services' pure cores (common/loop)
using namespace std::chrono_literals;

void PlannerService::on_configure() {
  const auto& e = node_.experiment();
  source_.emplace(e.scenario, e.table_chunk_rows);
  const dds::QosProfile window_qos = node_.qos(kTableWindowProfile);
  plan_ = TableStreamPlan::make(source_->total_rows(), e.table_chunk_rows, window_qos);
  writer_ = node_.control().create_writer(dds::topics::dcal_table, window_qos);
  writer_->on_event([](const dds::Event& ev) {
    if (ev.kind == dds::Event::Kind::PublicationMatched)
      spdlog::info("table readers matched: {}", ev.count);
    else if (ev.kind == dds::Event::Kind::OfferedIncompatibleQos)
      spdlog::error("table: a reader has incompatible QoS ({})", ev.policy);
  });
  if (plan_.streamed()) {
    // No lock here: this runs on the telemetry participant's receive thread.
    stats_r_ = node_.telemetry().create_reader(dds::topics::service_stats, node_.qos(dds::topics::service_stats));
    const std::uint32_t robot = e.robot_id;
    stats_r_->on_data([this, robot](const dds::ServiceStatsMsg& m) {
      if (m.service != "controller" || !m.controller || m.experiment_id != robot) return;
      const std::uint64_t rows = m.controller->progress_row + 1;  // rows up to the one it is at
      std::uint64_t cur = progress_.load(std::memory_order_relaxed);
      while (rows > cur && !progress_.compare_exchange_weak(cur, rows, std::memory_order_relaxed)) {
      }
    });
  }
  write_ahead();
  spdlog::info("table {}: {} rows of {}x{}, {} chunks of <= {} rows; {}", source_->table_id(), plan_.total_rows,
               source_->n(), source_->r(), plan_.total_chunks, plan_.chunk_rows,
               plan_.streamed() ? "streamed " + std::to_string(plan_.look_ahead_chunks) + " chunks ahead of the controller"
                                : std::string("written whole"));
  node_.set_detail("table " + std::to_string(source_->table_id()) + ": " + std::to_string(plan_.total_rows) + " rows");
}

void PlannerService::write_ahead() {
  const std::uint64_t reached = progress_.load(std::memory_order_relaxed) / plan_.chunk_rows;  // its chunk
  while (next_chunk_ < plan_.total_chunks && next_chunk_ < reached + plan_.look_ahead_chunks) {
    source_->chunk(next_chunk_, chunk_);
    if (!writer_->write(chunk_))
      throw std::runtime_error("writing table chunk at row " + std::to_string(chunk_.first_row) + " failed");
    ++next_chunk_;
  }
}

std::string PlannerService::waiting_for() { return writer_->matched_readers() >= 1 ? "" : "a table reader"; }

Lifecycle::Update PlannerService::on_update() {
  write_ahead();
  node_.sleep_for(plan_.streamed() && next_chunk_ < plan_.total_chunks ? 5ms : 100ms);
  return Update::Continue;
}

void PlannerService::publish_stats() {
  dds::ServiceStatsMsg m;
  auto& p = m.planner.emplace();
  p.table_id = source_->table_id();
  p.total_rows = plan_.total_rows;
  p.rows_written = std::min<std::uint64_t>(next_chunk_ * plan_.chunk_rows, plan_.total_rows);
  p.chunks_written = next_chunk_;
  p.look_ahead_rows = plan_.look_ahead_rows();
  p.controller_rows = progress_.load();
  node_.publish_stats(m);
}

std::string PlannerService::on_deactivate(bool /*finished*/) {
  return std::to_string(std::min<std::uint64_t>(next_chunk_ * plan_.chunk_rows, plan_.total_rows)) + " of " +
         std::to_string(plan_.total_rows) + " rows written";
}

void PlannerService::on_shutdown() {
  stats_r_.reset();
  writer_.reset();
}

}  // namespace dcalnet::svc
