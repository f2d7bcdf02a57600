#include "telemetry/telemetry_service.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace dcalnet::svc {
using namespace dcalnet::loop;  // the services' pure cores (common/loop)
using namespace std::chrono_literals;

void TelemetryService::write(const nlohmann::json& j) {
  ++samples_;
  if (rec_.is_open()) rec_ << j.dump() << '\n';
}

void TelemetryService::on_configure() {
  view_.emplace(node_.experiment().scenario);
  if (!record_.empty()) {
    rec_.open(record_);
    if (!rec_) throw std::invalid_argument("--record = '" + record_.string() + "': cannot open for writing");
    spdlog::info("recording every telemetry sample to {}", record_.string());
  }
  auto& tele = node_.telemetry();
  truth_r_ = tele.create_reader(dds::topics::plant_truth, node_.qos(dds::topics::plant_truth));
  est_r_ = tele.create_reader(dds::topics::param_estimate, node_.qos(dds::topics::param_estimate));
  applied_r_ = tele.create_reader(dds::topics::applied_torque, node_.qos(dds::topics::applied_torque));
  status_r_ = tele.create_reader(dds::topics::adaptation_status, node_.qos(dds::topics::adaptation_status));
  links_r_ = tele.create_reader(dds::topics::link_stats, node_.qos(dds::topics::link_stats));
  hb_r_ = tele.create_reader(dds::topics::heartbeat, node_.qos(dds::topics::heartbeat));
  stats_r_ = tele.create_reader(dds::topics::service_stats, node_.qos(dds::topics::service_stats));
  truth_r_->on_data([this](const dds::PlantTruthMsg& x) { std::lock_guard lk(m_); view_->on_truth(x); write(to_json(x)); });
  est_r_->on_data([this](const dds::ParamEstimateMsg& x) { std::lock_guard lk(m_); view_->on_estimate(x); write(to_json(x)); });
  applied_r_->on_data([this](const dds::TorqueCommandMsg& x) { std::lock_guard lk(m_); write(to_json(x, "applied_torque")); });
  status_r_->on_data([this](const dds::AdaptationStatusMsg& x) { std::lock_guard lk(m_); view_->on_status(x); write(to_json(x)); });
  links_r_->on_data([this](const dds::LinkStatsMsg& x) { std::lock_guard lk(m_); view_->on_link_stats(x); write(to_json(x)); });
  hb_r_->on_data([this](const dds::HeartbeatMsg& x) { std::lock_guard lk(m_); view_->on_heartbeat(x); write(to_json(x)); });
  stats_r_->on_data([this](const dds::ServiceStatsMsg& x) { std::lock_guard lk(m_); view_->on_stats(x); write(to_json(x)); });
  node_.set_detail(record_.empty() ? "" : "recording " + record_.string());
}

Lifecycle::Update TelemetryService::on_update() {
  if (!node_.sleep_for(1s)) return Update::Continue;  // stopping: the runner sees it
  std::lock_guard lk(m_);
  std::printf("%s\n", view_->status_line().c_str());
  std::fflush(stdout);
  if (rec_.is_open()) rec_.flush();
  return Update::Continue;
}

std::string TelemetryService::on_deactivate(bool /*finished*/) {
  on_shutdown();  // readers first: no handler may run while the view and the file go away
  std::lock_guard lk(m_);
  std::printf("%s\n", view_->status_line().c_str());
  if (rec_.is_open()) {
    rec_.flush();
    spdlog::info("{} samples recorded to {}", samples_, record_.string());
  }
  return std::to_string(samples_) + " samples";
}

void TelemetryService::on_shutdown() {
  truth_r_.reset();
  est_r_.reset();
  applied_r_.reset();
  status_r_.reset();
  links_r_.reset();
  hb_r_.reset();
  stats_r_.reset();
}

}  // namespace dcalnet::svc
