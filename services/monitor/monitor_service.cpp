#include "monitor/monitor_service.hpp"

#include <spdlog/spdlog.h>

#include "loop/links.hpp"
#include "loop/table_transfer.hpp"

namespace dcalnet::svc {
using namespace dcalnet::loop;  // the services' pure cores (common/loop)
using namespace std::chrono_literals;

MonitorService::MonitorService(ServiceNode& node, std::filesystem::path out)
    : node_(node), e_(node.experiment()), out_(std::move(out)),
      target_(static_cast<std::uint64_t>(e_.scenario.steps())) {}

void MonitorService::on_configure() {
  MonitorConfig mc;
  mc.scenario = e_.scenario;
  mc.law = e_.law;
  mc.out_dir = out_;
  mc.thresholds = e_.monitor;
  // Lockstep: a state the emulator dropped is never answered, so its row need not wait for a
  // later estimate (the plant's flow control would stall behind a long partition otherwise).
  if (e_.mode == experiment::Mode::Lockstep) mc.state_lost = lockstep_state_lost(e_);
  std::filesystem::create_directories(out_);
  // A record in --out is a previous life's of this run (launch refuses a folder holding one):
  // this life continues it (MonitorCore: replay, then join the running loop).
  for (const char* f : {"timeseries.csv.partial", "timeseries.csv.prev", "timeseries.csv", "monitor.resume.json"})
    if (std::filesystem::exists(out_ / f)) mc.resume = true;
  core_ = std::make_unique<MonitorCore>(mc);
  auto& tele = node_.telemetry();
  truth_r_ = tele.create_reader(dds::topics::plant_truth, node_.qos(dds::topics::plant_truth));
  est_r_ = tele.create_reader(dds::topics::param_estimate, node_.qos(dds::topics::param_estimate));
  applied_r_ = tele.create_reader(dds::topics::applied_torque, node_.qos(dds::topics::applied_torque));
  links_r_ = tele.create_reader(dds::topics::link_stats, node_.qos(dds::topics::link_stats));
  hb_r_ = tele.create_reader(dds::topics::heartbeat, node_.qos(dds::topics::heartbeat));
  stats_r_ = tele.create_reader(dds::topics::service_stats, node_.qos(dds::topics::service_stats));
  // A resumed life reports rows only once it has joined: until then the lockstep plant must not
  // wait for it (it waits only while a status writer is matched).
  if (!core_->joining())
    status_w_ = tele.create_writer(dds::topics::adaptation_status, node_.qos(dds::topics::adaptation_status));
  latest_w_ = tele.create_writer(dds::topics::param_estimate_latest, node_.qos(dds::topics::param_estimate_latest));
  truth_r_->on_event([this](const dds::Event& ev) {
    if (ev.kind == dds::Event::Kind::SampleLost) lost_events_ = static_cast<std::uint64_t>(ev.count);
  });
  // The listeners only queue; the service thread does the work (watch()).
  // Another experiment's samples (same domains, another robot_id) are dropped before any queue or
  // statistic and counted (MonitorStats.foreign_experiment). LinkStatistics carries no robot_id.
  const auto ours = [this](std::uint32_t robot) {
    if (robot == e_.robot_id) return true;
    foreign_experiment_.fetch_add(1, std::memory_order_relaxed);
    return false;
  };
  truth_r_->on_data([this, ours](const dds::PlantTruthMsg& m) { if (ours(m.robot_id)) truths_.push(m); });
  est_r_->on_data([this, ours](const dds::ParamEstimateMsg& m) { if (ours(m.robot_id)) estimates_.push(m); });
  applied_r_->on_data([this, ours](const dds::TorqueCommandMsg& m) { if (ours(m.robot_id)) applied_.push(m); });
  links_r_->on_data([this](const dds::LinkStatsMsg& m) { links_.push(m); });
  // another experiment's "done" must not end this record
  hb_r_->on_data([this, ours](const dds::HeartbeatMsg& m) { if (ours(m.experiment_id)) beats_.push(m); });
  stats_r_->on_data([this](const dds::ServiceStatsMsg& m) {
    if (m.experiment_id == e_.robot_id) stats_.push(m);  // another experiment's are not this run's
  });
  node_.set_detail(core_->joining() ? "resuming the record in " + out_.string() + " (life " +
                                          std::to_string(core_->resume_info().lives) + ")"
                                    : "recording into " + out_.string());
}

void MonitorService::drain() {
  while (stats_.pop(sm_)) core_->on_stats(sm_);
  while (beats_.pop(hm_)) {
    core_->on_heartbeat(hm_, wall());
    if (hm_.service == "plant" && hm_.state == dds::ServiceState::Stopped && hm_.detail == "done" && !done_beat_) {
      done_beat_ = true;
      plant_done_at_ = wall();
    }
  }
  // Done once both came — the heartbeat and the final counters travel on two topics, in no
  // promised order; the counters say up to which step to record.
  if (done_beat_ && !plant_done_) {
    if (const auto d = core_->plant_steps_done()) {
      plant_done_ = true;
      target_ = *d;
      spdlog::info("plant done after {} steps; recording the rest", target_);
    }
  }
  while (truths_.pop(tm_)) core_->on_truth(tm_);
  while (estimates_.pop(em_)) {
    core_->on_estimate(em_);
    last_em_ = em_;
    have_est_ = true;
    if (++est_count_ % 10 == 0) latest_w_->write(em_);
  }
  while (applied_.pop(am_)) core_->on_applied(am_);
  while (links_.pop(lm_)) core_->on_link_stats(lm_);
}

void MonitorService::write_status() {
  if (!status_w_ && !core_->joining()) {
    status_w_ = node_.telemetry().create_writer(dds::topics::adaptation_status, node_.qos(dds::topics::adaptation_status));
    spdlog::info("joined the running loop: step {} is this life's first row; gaps {}", core_->next_seq(),
                 core_->record_json()["gaps"].dump());
  }
  if (status_w_ && core_->take_status_due()) status_w_->write(core_->status());
}

void MonitorService::watch() {
  drain();
  core_->process();
  write_status();
  const double now = wall();
  if (now >= next_flush_) {  // a killed monitor (or launcher) loses at most this much of the record
    next_flush_ = now + kFlushPeriodS;
    core_->flush();
  }
  if (now >= next_hb_check_) {
    next_hb_check_ = now + 0.1;
    core_->check_heartbeats(now);
    node_.set_time(core_->status().t);
  }
}

Lifecycle::Update MonitorService::on_update() {
  watch();
  if (plant_done_ && core_->next_seq() >= target_) {
    core_->close_gap(target_);
    complete_ = true;
    return Update::Finished;
  }
  if (done_beat_ && wall() - plant_done_at_ > 3.0) {
    if (!plant_done_) spdlog::warn("no final counters from the plant 3 s after its \"done\"; recording up to step {}", target_);
    reason_ = plant_done_ ? "rows missing after the plant finished" : "the plant's final counters never came";
    spdlog::warn("{}: recorded {} of {}; writing what there is", reason_, core_->next_seq(), target_);
    core_->process(true, target_);
    core_->close_gap(target_);  // what never came is a gap of the record, reported
    complete_ = core_->next_seq() >= target_;
    return Update::Finished;
  }
  node_.sleep_for(2ms);
  return Update::Continue;
}

std::string MonitorService::on_deactivate(bool finished) {
  if (!finished) {
    // Stopped before the plant finished: every row any sample named is written, incomplete
    // ones with what they have (counted in network.json "monitor").
    reason_ = "stopped";
    drain();
    core_->process(true, core_->horizon());
  }
  if (have_est_) latest_w_->write(last_em_);
  const auto steps = static_cast<std::uint64_t>(e_.scenario.steps());
  const bool run_complete = complete_ && target_ == steps;
  const nlohmann::json extra = {
      {"source", "monitor"},
      {"mode", experiment::to_string(e_.mode)},
      {"experiment", e_.name},
      {"steps_planned", steps},
      {"plant_steps_done", plant_done_ ? nlohmann::json(target_) : nlohmann::json(nullptr)},
      {"plant_done", plant_done_},
      {"table_id", table_id_for(e_.scenario)},
      {"sample_lost_events", lost_events_.load()},
      {"mailbox_dropped", truths_.dropped() + estimates_.dropped() + applied_.dropped()},
      {"foreign_experiment", foreign_experiment_.load(std::memory_order_relaxed)}};
  core_->finish(run_complete, reason_.empty() ? "plant ended early" : reason_, extra);
  write_status();
  if (status_w_) status_w_->wait_for_acknowledgments(1s);
  latest_w_->wait_for_acknowledgments(500ms);
  spdlog::info("run folder {} written: {} rows, alarms 0x{:x}{}{}", out_.string(), core_->rows(), core_->alarms(),
               run_complete ? "" : " (incomplete)",
               core_->gap_rows() ? ", steps not recorded: " + core_->record_json()["gaps"].dump() : "");
  return "done";
}

void MonitorService::publish_stats() {
  dds::ServiceStatsMsg m;
  m.monitor = core_->monitor_stats();
  m.monitor->mailbox_dropped = truths_.dropped() + estimates_.dropped() + applied_.dropped() + stats_.dropped();
  m.monitor->sample_lost_events = lost_events_.load();
  m.monitor->foreign_experiment = foreign_experiment_.load(std::memory_order_relaxed);
  node_.publish_stats(m);
}

void MonitorService::on_shutdown() {
  // Readers first: no listener may run while the queues go away.
  truth_r_.reset();
  est_r_.reset();
  applied_r_.reset();
  links_r_.reset();
  hb_r_.reset();
  stats_r_.reset();
  status_w_.reset();
  latest_w_.reset();
}

}  // namespace dcalnet::svc
