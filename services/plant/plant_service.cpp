#include "plant/plant_service.hpp"

#include <time.h>

#include <cerrno>

#include <spdlog/spdlog.h>

#include "analysis/metrics.hpp"
#include "loop/links.hpp"
#include "model/scara_model.hpp"

namespace dcalnet::svc {
using namespace dcalnet::loop;  // the services' pure cores (common/loop)
using namespace std::chrono_literals;

namespace {
void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && !stop_requested()) {
  }
}

/// Samples the outboxes hold: 4 s of a realtime run, about the time an acknowledgment round takes
/// many times over in lockstep.
constexpr std::size_t kOutbox = 4096;
}  // namespace

PlantService::PlantService(ServiceNode& node, bool callback_path)
    : node_(node),
      e_(node.experiment()),
      callback_path_(callback_path),
      lockstep_(e_.mode == experiment::Mode::Lockstep),
      steps_(static_cast<std::uint64_t>(e_.scenario.steps())),
      period_ns_(static_cast<std::int64_t>(std::llround(e_.scenario.control_period * 1e9))),
      timeout_(static_cast<std::int64_t>(e_.plant.lockstep_timeout_s * 1e9)),
      step_base_(linkemu::TimeBase::lockstep(e_.scenario.control_period)) {}

PlantService::~PlantService() { on_shutdown(); }

void PlantService::on_configure() {
  const scenario::Scenario& s = e_.scenario;
  arm_ = std::make_shared<const model::ScaraModel>(s.arm);
  core_ = std::make_unique<PlantCore>(arm_, s.plant_config(), e_.plant, s.control_period);
  loop_ = std::make_unique<LoopMonitor>(static_cast<std::uint64_t>(e_.plant.max_command_age_steps), lockstep_ ? 0 : 1);
  const linkemu::LinkConfig cmd_link = link_config(e_, LinkRole::Command);
  // Lockstep: the links' per-seq fates, the same draws the controller's emulator makes.
  state_fate_.emplace(link_config(e_, LinkRole::State), e_.seed);
  cmd_fate_.emplace(cmd_link, e_.seed);
  if (lockstep_) {  // network faults act on the steps of their windows (realtime: on the wire)
    state_fate_->set_fault_windows(lockstep_fault_windows(e_, LinkRole::State));
    cmd_fate_->set_fault_windows(lockstep_fault_windows(e_, LinkRole::Command));
  }
  st_.robot_id = truth_.robot_id = applied_.robot_id = e_.robot_id;
  smp_.resize(arm_->dof(), arm_->param_count());

  state_writer_ = node_.control().create_writer(dds::topics::joint_state, node_.qos(dds::topics::joint_state));
  truth_writer_ = node_.telemetry().create_writer(dds::topics::plant_truth, node_.qos(dds::topics::plant_truth));
  applied_writer_ =
      node_.telemetry().create_writer(dds::topics::applied_torque, node_.qos(dds::topics::applied_torque));
  stats_writer_ = node_.telemetry().create_writer(dds::topics::link_stats, node_.qos(dds::topics::link_stats));
  truth_out_ = std::make_unique<Outbox<dds::PlantTruthMsg>>(*truth_writer_, kOutbox);
  applied_out_ = std::make_unique<Outbox<dds::TorqueCommandMsg>>(*applied_writer_, kOutbox);
  if (lockstep_) {
    const dds::QosProfile truth_qos = node_.qos(dds::topics::plant_truth);
    const auto every = static_cast<std::uint64_t>(std::max(1, e_.monitor.status_every));
    const auto depth = static_cast<std::uint64_t>(std::max(1, truth_qos.history_depth));
    if (truth_qos.history == dds::QosProfile::History::KeepLast && depth > 2 * every) lead_ = depth - 2 * every;
    else if (truth_qos.history == dds::QosProfile::History::KeepLast)
      spdlog::warn("truth history depth {} <= 2 x monitor status_every {}: no lockstep flow control; the "
                   "monitor may miss samples", depth, every);
    status_r_ = node_.telemetry().create_reader(dds::topics::adaptation_status,
                                                                         node_.qos(dds::topics::adaptation_status));
    // No lock in this callback: it runs on the telemetry participant's receive thread, which
    // also carries the acknowledgments the plant's telemetry writers may be waiting for.
    status_r_->on_data([this](const dds::AdaptationStatusMsg& m) {
      // Another experiment's monitor must not pace this plant (0: a status before the monitor's first
      // estimate, which names the robot — MonitorCore leaves it unset until then).
      if (m.robot_id != e_.robot_id && m.robot_id != 0) {
        foreign_experiment_.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      const auto rows = static_cast<std::uint64_t>(std::llround(m.t / e_.scenario.control_period)) + 1;
      std::uint64_t cur = recorded_.load(std::memory_order_relaxed);
      while (rows > cur && !recorded_.compare_exchange_weak(cur, rows, std::memory_order_relaxed)) {
      }
      cv_.notify_all();  // a missed wake-up costs one 20 ms wait of on_update at most
    });
  }
  state_writer_->on_event([](const dds::Event& ev) {
    if (ev.kind == dds::Event::Kind::OfferedIncompatibleQos)
      spdlog::error("joint_state: a reader has incompatible QoS ({})", ev.policy);
  });
  auto raw = node_.control().create_reader(dds::topics::torque_command, node_.qos(dds::topics::torque_command));
  if (lockstep_) {
    plain_cmds_ = std::move(raw);
  } else {
    // Commands land in the inbox with their arrival stamp (CLOCK_REALTIME), after the emulated
    // delay (the link's release thread) or on arrival (a link that delays nothing).
    dds::ImpairedReaderOptions<dds::TorqueCommandMsg> ro;
    ro.release_thread = delays_samples(cmd_link);
    // Another experiment's commands (same domains): dropped before the link emulator, the arbiter
    // and every statistic, counted (PlantStats.foreign_experiment).
    ro.accept = [robot = e_.robot_id](const dds::TorqueCommandMsg& c) { return c.robot_id == robot; };
    impaired_cmds_ = std::make_unique<dds::ImpairedReader<dds::TorqueCommandMsg>>(
        std::move(raw), linkemu::LinkEmulator(cmd_link, e_.seed), ro);
    impaired_cmds_->on_data([this](const dds::TorqueCommandMsg& c) { inbox_.push(c, dds::wall_now_ns()); });
  }
}

std::string PlantService::waiting_for() {
  const int cmd_writers = lockstep_ ? plain_cmds_->matched_writers() : impaired_cmds_->matched_writers();
  if (state_writer_->matched_readers() < 1 || cmd_writers < 1) return "the controller";
  if (truth_writer_->matched_readers() < 1 || applied_writer_->matched_readers() < 1) return "the monitor";
  return {};
}

void PlantService::on_activate(bool /*late_join*/) {
  spdlog::info("running {} steps ({}), period {} s", steps_, experiment::to_string(e_.mode), e_.scenario.control_period);
  t0_ns_ = dds::steady_now_ns() + period_ns_;
  if (!lockstep_) return;
  {
    std::lock_guard lk(m_);
    next_step();
  }
  // Installed unlocked: on_data first replays what already arrived, through the handler.
  plain_cmds_->on_data([this](const dds::TorqueCommandMsg& c) {
    if (c.robot_id != e_.robot_id) {  // another experiment's: before the arbiter and every counter
      foreign_experiment_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const std::int64_t arrival = dds::wall_now_ns();
    if (!callback_path_) {
      inbox_.push(c, arrival);
      return;
    }
    std::lock_guard lk2(m_);
    on_command(c, arrival);
  });
}

void PlantService::begin_step() {
  const Measurement& m = core_->measure();
  st_.seq = k_;
  st_.plant_time = m.t;
  st_.q = m.xp;
  st_.qd = m.xv;
  st_.send_stamp_ns = dds::wall_now_ns();
  loop_->state_sent(k_, st_.send_stamp_ns);
  state_writer_->write(st_);  // the loop's critical path: before any telemetry
  step_start_ns_ = dds::steady_now_ns();
  answered_ = false;
  truth_.seq = k_;
  truth_.t = m.t;
  truth_.theta = core_->plant().theta_true();
  truth_.payload_mass = core_->plant().payload_mass();
  truth_.q = core_->plant().q();
  truth_.qd = core_->plant().qd();
  truth_out_->post(truth_);
  node_.set_time(m.t);
}

bool PlantService::may_begin() const {
  return lead_ == 0 || k_ < recorded_.load(std::memory_order_relaxed) + lead_ || status_r_->matched_writers() == 0;
}

void PlantService::next_step() {
  if (may_begin()) {
    gated_ = false;
    begin_step();
    return;
  }
  if (!gated_) ++gate_waits_;
  gated_ = true;  // the service thread begins it once the monitor has caught up
  gated_since_ns_ = dds::steady_now_ns();
}

void PlantService::offer(const dds::TorqueCommandMsg& c, std::int64_t arrival_ns) {
  if (c.state_seq > k_) {
    // Answers a state never published: rejected and counted by the arbiter, and kept away from
    // the loop statistics and the link emulator (whose Gilbert–Elliott chain would have to run
    // up to a forged seq).
    (void)core_->offer_now(c);
    return;
  }
  loop_->answer(c.state_seq, arrival_ns, k_);
  CommandArbiter::Offer v = CommandArbiter::Offer::Accepted;
  if (lockstep_) {
    const LockstepFate fs = lockstep_fate(*state_fate_, step_base_, c.state_seq);
    const LockstepFate fc = lockstep_fate(*cmd_fate_, step_base_, c.state_seq);
    if (c.tau.size() != 0 && !fc.lost) lockstep_cmd_stats_.record(c.seq, c.send_stamp_ns, arrival_ns);
    if (!core_->offer_lockstep(c, {fs.lost, fs.delay_steps}, {fc.lost, fc.delay_steps}, &v)) return;
  } else {
    v = core_->offer_now(c);
  }
  if (v != CommandArbiter::Offer::Accepted && v != CommandArbiter::Offer::Empty)
    spdlog::debug("step {}: command for state {} rejected: {}", k_, c.state_seq, to_string(v));
}

void PlantService::complete_step() {
  loop_->tick(k_);
  const AppliedTorque& a = core_->apply_and_advance();
  // The run ends like the in-process loop's when the state leaves the divergence bound.
  smp_.q = truth_.q;
  smp_.qd = truth_.qd;
  smp_.theta_hat = truth_.theta;  // the plant does not know Θ̂; the monitor checks it
  smp_.tau = a.tau;
  const char* why = analysis::divergence_reason(smp_, analysis::DivergenceBound{});
  applied_.seq = k_;
  applied_.state_seq = a.state_seq;
  applied_.tau = a.tau;
  const std::string_view kind = to_string(a.kind);
  applied_.law.assign(kind.data(), kind.size());
  const std::uint64_t k = k_++;
  if (why) {
    diverged_ = why;
    spdlog::warn("step {} (t = {:.3f} s): diverged: {}; ending the run", k, truth_.t, why);
  }
  if (!done() && lockstep_) next_step();  // state k+1 goes out before applied k (telemetry)
  applied_.send_stamp_ns = dds::wall_now_ns();
  applied_out_->post(applied_);
  // Only what the service thread waits for (the run's end, a gated step) wakes it: a wake-up
  // per step would cost a context switch per step on the lockstep path.
  if (done() || gated_) cv_.notify_all();
}

void PlantService::on_command(const dds::TorqueCommandMsg& c, std::int64_t arrival_ns) {
  if (closed_ || done() || gated_) return;  // gated: state k_ is not out yet, nothing answers it
  offer(c, arrival_ns);
  if (c.state_seq == k_) {
    answered_ = true;
    complete_step();
  }
}

void PlantService::realtime_tick() {
  const std::int64_t due = t0_ns_ + static_cast<std::int64_t>(k_) * period_ns_;
  sleep_until_ns(due);
  if (node_.stop_requested()) return;
  if (dds::steady_now_ns() > due + period_ns_) ++overruns_;  // woke a whole period late
  std::lock_guard lk(m_);
  begin_step();
  std::int64_t arrival = 0;
  while (inbox_.pop(c_, &arrival)) offer(c_, arrival);
  complete_step();
}

Lifecycle::Update PlantService::on_update() {
  if (!lockstep_) {
    realtime_tick();
    return done() ? Update::Finished : Update::Continue;
  }
  std::unique_lock lk(m_);
  if (!callback_path_) {
    lk.unlock();
    std::int64_t arrival = 0;
    const bool got = inbox_.pop_wait(c_, 20ms, &arrival);
    lk.lock();
    if (got) on_command(c_, arrival);
  } else {
    cv_.wait_for(lk, 20ms, [&] { return done() || (gated_ && may_begin()); });
  }
  if (gated_) {
    const bool late = dds::steady_now_ns() - gated_since_ns_ > timeout_.count();
    if (late) {
      ++gate_timeouts_;
      spdlog::warn("step {}: the monitor reported {} rows for {} s; going on (it may miss samples)", k_,
                   recorded_.load(), e_.plant.lockstep_timeout_s);
    }
    if (late || may_begin()) {
      spdlog::debug("step {}: waited {:.1f} ms for the monitor ({} rows recorded)", k_,
                    static_cast<double>(dds::steady_now_ns() - gated_since_ns_) * 1e-6, recorded_.load());
      gated_ = false;
      begin_step();
    }
    return Update::Continue;
  }
  // No answer to state k within lockstep_timeout_s: declared lost, the previous command held.
  if (!done() && !answered_ && dds::steady_now_ns() - step_start_ns_ > timeout_.count()) {
    core_->declare_timeout();
    spdlog::debug("step {}: no answer within {} s: holding", k_, e_.plant.lockstep_timeout_s);
    complete_step();
  }
  return done() ? Update::Finished : Update::Continue;
}

dds::ServiceStatsMsg PlantService::stats_msg() const {
  dds::ServiceStatsMsg m;
  auto& p = m.plant.emplace();
  core_->fill_stats(p);
  p.steps_done = k_;  // the steps this service completed
  p.steps_planned = steps_;
  p.foreign_experiment = foreign_experiment_.load(std::memory_order_relaxed) +
                         (impaired_cmds_ ? impaired_cmds_->counters().not_accepted : 0);
  p.mode = experiment::to_string(e_.mode);
  p.loop_answered = loop_->answered();
  p.loop_lost = loop_->lost();
  p.loop_late = loop_->late();
  p.loop_p50_us = loop_->latency().quantile_ns(0.5) * 1e-3;
  p.loop_p99_us = loop_->latency().quantile_ns(0.99) * 1e-3;
  p.overruns = overruns_;
  p.inbox_dropped = inbox_.dropped();
  p.monitor_waits = gate_waits_;
  p.monitor_wait_timeouts = gate_timeouts_;
  p.telemetry_backpressure = truth_out_->blocked() + applied_out_->blocked();
  p.telemetry_write_failed = truth_out_->failed() + applied_out_->failed();
  p.diverged = diverged_.value_or("");
  return m;
}

void PlantService::publish_stats() {
  std::lock_guard lk(m_);
  if (!stats_writer_) return;
  dds::LinkStatsMsg ls = impaired_cmds_ ? impaired_cmds_->link_stats() : dds::make_link_stats("", lockstep_cmd_stats_);
  ls.link = to_string(LinkRole::Command);
  stats_writer_->write(ls);
  ls.link = "loop";
  loop_->fill(ls);
  stats_writer_->write(ls);
  auto stats = stats_msg();
  node_.publish_stats(stats);
}

std::string PlantService::on_deactivate(bool finished) {
  {
    std::lock_guard lk(m_);
    closed_ = true;  // no step after this
  }
  if (!lockstep_ && finished) {
    // Answers still in flight to the last states: counted (late), not applied — no step left.
    node_.sleep_for(std::chrono::nanoseconds(period_ns_ * e_.plant.max_command_age_steps));
    std::lock_guard lk(m_);
    std::int64_t arrival = 0;
    while (inbox_.pop(c_, &arrival)) loop_->answer(c_.state_seq, arrival, k_);
  }
  std::unique_lock lk(m_);
  loop_->finish(k_);
  if (!finished) {
    spdlog::info("stopped at step {} of {}", k_, steps_);
    return "stopped at step " + std::to_string(k_);
  }
  // Everything the monitor needs is delivered before "done".
  lk.unlock();  // never wait on DDS with the lock a DDS callback may need
  const int signals = stop_signals();  // a signal meanwhile (the launcher's SIGTERM): stop now
  const auto give_up = [&] { return stop_signals() > signals; };
  const bool delivered = truth_out_->flush(5s, give_up) && applied_out_->flush(5s, give_up);
  if (!delivered) spdlog::warn("telemetry not acknowledged within 5 s; the monitor may lack the last samples");
  lk.lock();
  const auto& ac = core_->arbiter().counters();
  spdlog::info("done: {} steps, {} commands applied, {} hold, {} safe hold ({} episodes), {} rejected, "
               "{} lost (emulated), {} timeouts; loop p50 {:.0f} us p99 {:.0f} us, {} late, {} lost",
               k_, ac.steps_command, ac.steps_hold, ac.steps_safe_hold, ac.safe_hold_episodes, ac.rejected(),
               core_->commands_lost(), core_->timeouts(), loop_->latency().quantile_ns(0.5) * 1e-3,
               loop_->latency().quantile_ns(0.99) * 1e-3, loop_->late(), loop_->lost());
  return "done";
}

void PlantService::on_shutdown() {
  plain_cmds_.reset();
  status_r_.reset();
  impaired_cmds_.reset();
  truth_out_.reset();  // writes what it still holds
  applied_out_.reset();
  state_writer_.reset();
  truth_writer_.reset();
  applied_writer_.reset();
  stats_writer_.reset();
}

}  // namespace dcalnet::svc
