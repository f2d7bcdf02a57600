#include "plant/plant_service.hpp"

#include <time.h>

#include <atomic>
#include <chrono>
#include <optional>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "analysis/metrics.hpp"
#include "analysis/sample.hpp"
#include "dds/link.hpp"
#include "model/scara_model.hpp"
#include "loop/plant_core.hpp"
#include "loop/links.hpp"
#include "svc/mailbox.hpp"
#include "svc/node.hpp"

namespace dcalnet::svc {
using namespace dcalnet::loop;  // the services' pure cores (common/loop)
namespace {

using namespace std::chrono_literals;

void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && !stop_requested()) {
  }
}

/// Every 500 steps in lockstep: see plant_service.hpp (histories of 1000 never overrun).
constexpr std::uint64_t kAckEvery = 500;

}  // namespace

int PlantService::run() {
  const scenario::Scenario& s = e_.scenario;
  const bool lockstep = e_.mode == experiment::Mode::Lockstep;
  const auto arm = std::make_shared<const model::ScaraModel>(s.arm);
  const int n = arm->dof();
  const double period = s.control_period;
  const auto steps = static_cast<std::uint64_t>(s.steps());
  experiment::PlantPolicy policy = e_.plant;
  PlantCore core(arm, s.plant_config(), policy, period);
  LoopMonitor loop(static_cast<std::uint64_t>(policy.max_command_age_steps), lockstep ? 0 : 1);
  const linkemu::LinkConfig cmd_link = link_config(e_, LinkRole::Command);
  const linkemu::LinkConfig state_link = link_config(e_, LinkRole::State);

  ServiceNode node("plant", e_, backend_of(e_, o_));
  try {
    auto state_writer = node.control().create_writer<dds::JointStateMsg>("dcalnet/joint_state", node.qos("control_state"));
    auto truth_writer = node.telemetry().create_writer<dds::PlantTruthMsg>("dcalnet/plant_truth", node.qos("truth"));
    auto applied_writer = node.telemetry().create_writer<dds::TorqueCommandMsg>("dcalnet/applied_torque", node.qos("truth"));
    auto stats_writer = node.telemetry().create_writer<dds::LinkStatsMsg>("dcalnet/link_stats", node.qos("telemetry"));
    state_writer->on_event([](const dds::Event& ev) {
      if (ev.kind == dds::Event::Kind::OfferedIncompatibleQos)
        spdlog::error("joint_state: a reader has incompatible QoS ({})", ev.policy);
    });

    // Commands land in the inbox with their arrival stamp (CLOCK_REALTIME) — from the link's
    // release thread (realtime, after the emulated delay) or the DDS listener (lockstep).
    Mailbox<dds::TorqueCommandMsg> inbox(1024);
    auto raw_cmds = node.control().create_reader<dds::TorqueCommandMsg>("dcalnet/torque_command",
                                                                        node.qos("control_command"));
    std::optional<dds::ImpairedReader<dds::TorqueCommandMsg>> impaired;
    linkemu::LinkStatsCollector lockstep_cmd_stats;
    std::unique_ptr<dds::Reader<dds::TorqueCommandMsg>> plain;
    if (lockstep) {
      plain = std::move(raw_cmds);
      plain->on_data([&](const dds::TorqueCommandMsg& c) { inbox.push(c, dds::wall_now_ns()); });
    } else {
      dds::ImpairedReaderOptions<dds::TorqueCommandMsg> ro;
      ro.release_thread = true;
      impaired.emplace(std::move(raw_cmds), linkemu::LinkEmulator(cmd_link, e_.seed), ro);
      impaired->on_data([&](const dds::TorqueCommandMsg& c) { inbox.push(c, dds::wall_now_ns()); });
    }
    auto cmd_reader_matched = [&] { return lockstep ? plain->matched_writers() : impaired->matched_writers(); };
    // Lockstep: the links' per-seq fates, the same draws the controller's emulator makes.
    const auto step_base = linkemu::TimeBase::lockstep(period);
    linkemu::LinkEmulator state_fate(state_link, e_.seed), cmd_fate(cmd_link, e_.seed);

    // --- counters as heartbeat detail and link stats ------------------------------------------
    std::uint64_t overruns = 0;
    std::optional<std::string> diverged;
    auto counters = [&](std::uint64_t done) {
      const auto& a = core.arbiter().counters();
      return nlohmann::json{
          {"steps_done", done}, {"steps_planned", steps}, {"mode", experiment::to_string(e_.mode)},
          {"applied_commands", a.steps_command}, {"hold_steps", a.steps_hold},
          {"safe_hold_steps", a.steps_safe_hold}, {"safe_hold_episodes", a.safe_hold_episodes},
          {"longest_outage_steps", a.longest_outage}, {"saturated_steps", core.plant().saturated_steps()},
          {"empty_answers", a.empty},
          {"rejected", {{"total", a.rejected()}, {"non_finite", a.rejected_nonfinite},
                        {"stale", a.rejected_stale}, {"older", a.rejected_older},
                        {"bad_size", a.rejected_size}, {"overflow", a.rejected_overflow}}},
          {"superseded", a.superseded},
          {"commands_lost_emulated", core.commands_lost()}, {"lockstep_timeouts", core.timeouts()},
          {"loop_answered", loop.answered()}, {"loop_lost", loop.lost()}, {"loop_late", loop.late()},
          {"loop_p50_us", loop.latency().quantile_ns(0.5) * 1e-3},
          {"loop_p99_us", loop.latency().quantile_ns(0.99) * 1e-3},
          {"overruns", overruns}, {"inbox_dropped", inbox.dropped()},
          {"diverged", diverged ? nlohmann::json(*diverged) : nlohmann::json(nullptr)}};
    };
    dds::LinkStatsMsg ls;
    auto publish_stats = [&](std::uint64_t done) {
      ls = impaired ? impaired->link_stats() : dds::make_link_stats("command", lockstep_cmd_stats);
      ls.link = to_string(LinkRole::Command);
      stats_writer->write(ls);
      ls.link = "loop";
      loop.fill(ls);
      stats_writer->write(ls);
      node.set_detail(counters(done).dump(), true);
    };

    // --- Ready: the controller and the monitor matched -----------------------------------------
    const auto matched = [&] {
      return state_writer->matched_readers() >= 1 && cmd_reader_matched() >= 1 &&
             truth_writer->matched_readers() >= 1 && applied_writer->matched_readers() >= 1;
    };
    node.set_detail("waiting for controller and monitor");
    const auto discovery = std::chrono::milliseconds(static_cast<long>(e_.discovery_timeout_s * 1000));
    if (!node.wait_until(matched, discovery)) {
      if (node.stop_requested()) {
        node.set_state(dds::ServiceState::Stopped, "stopped before matching");
        return kExitOk;
      }
      spdlog::warn("not matched after {} s (state readers {}, command writers {}, truth readers {}); waiting on",
                   e_.discovery_timeout_s, state_writer->matched_readers(), cmd_reader_matched(),
                   truth_writer->matched_readers());
      node.wait_until(matched, std::chrono::hours(24 * 365));
    }
    node.set_state(dds::ServiceState::Ready, "matched");
    if (!node.wait_for_start()) {
      node.set_state(dds::ServiceState::Stopped, "stopped before Start");
      return kExitOk;
    }
    node.set_state(dds::ServiceState::Running, counters(0).dump());
    spdlog::info("running {} steps ({}), period {} s", steps, experiment::to_string(e_.mode), period);

    // --- the loop ---------------------------------------------------------------------------
    dds::JointStateMsg st;
    st.robot_id = e_.robot_id;
    dds::PlantTruthMsg truth;
    truth.robot_id = e_.robot_id;
    dds::TorqueCommandMsg applied, c;
    applied.robot_id = e_.robot_id;
    analysis::Sample smp;
    smp.resize(n, arm->param_count());
    const analysis::DivergenceBound bound;
    const auto timeout = std::chrono::nanoseconds(static_cast<std::int64_t>(policy.lockstep_timeout_s * 1e9));
    const auto period_ns = static_cast<std::int64_t>(std::llround(period * 1e9));
    auto next_report = std::chrono::steady_clock::now() + 1s;
    const std::int64_t t0 = dds::steady_now_ns() + period_ns;
    std::int64_t arrival_end = 0;
    std::uint64_t k = 0;
    for (; k < steps && !node.stop_requested(); ++k) {
      if (!lockstep) {
        const std::int64_t due = t0 + static_cast<std::int64_t>(k) * period_ns;
        sleep_until_ns(due);
        if (dds::steady_now_ns() > due + period_ns) ++overruns;  // woke a whole period late
      }
      const Measurement& m = core.measure();
      st.seq = k;
      st.plant_time = m.t;
      st.q = m.xp;
      st.qd = m.xv;
      st.send_stamp_ns = dds::wall_now_ns();
      loop.state_sent(k, st.send_stamp_ns);
      state_writer->write(st);
      truth.seq = k;
      truth.t = m.t;
      truth.theta = core.plant().theta_true();
      truth.payload_mass = core.plant().payload_mass();
      truth.q = core.plant().q();
      truth.qd = core.plant().qd();
      truth_writer->write(truth);

      std::int64_t arrival = 0;
      if (lockstep) {
        bool answered = false;
        const auto until = std::chrono::steady_clock::now() + timeout;
        while (!answered && !node.stop_requested()) {
          const auto left = until - std::chrono::steady_clock::now();
          if (left <= 0ns) break;
          if (!inbox.pop_wait(c, std::min<std::chrono::nanoseconds>(left, 20ms), &arrival)) continue;
          answered = c.state_seq == k;
          loop.answer(c.state_seq, arrival, k);
          const LockstepFate fs = lockstep_fate(state_fate, step_base, c.state_seq);
          const LockstepFate fc = lockstep_fate(cmd_fate, step_base, c.state_seq);
          if (c.tau.size() != 0 && !fc.lost) lockstep_cmd_stats.record(c.seq, c.send_stamp_ns, arrival);
          CommandArbiter::Offer v = CommandArbiter::Offer::Accepted;
          if (core.offer_lockstep(c, {fs.lost, fs.delay_steps}, {fc.lost, fc.delay_steps}, &v) &&
              v != CommandArbiter::Offer::Accepted && v != CommandArbiter::Offer::Empty)
            spdlog::debug("step {}: command for state {} rejected: {}", k, c.state_seq, to_string(v));
        }
        if (!answered && !node.stop_requested()) {
          core.declare_timeout();
          spdlog::debug("step {}: no answer within {} s: holding", k, policy.lockstep_timeout_s);
        }
      } else {
        while (inbox.pop(c, &arrival)) {
          loop.answer(c.state_seq, arrival, k);
          const auto v = core.offer_now(c);
          if (v != CommandArbiter::Offer::Accepted && v != CommandArbiter::Offer::Empty)
            spdlog::debug("step {}: command for state {} rejected: {}", k, c.state_seq, to_string(v));
        }
      }
      loop.tick(k);

      const AppliedTorque& a = core.apply_and_advance();
      applied.seq = k;
      applied.state_seq = a.state_seq;
      applied.tau = a.tau;
      const std::string_view kind = to_string(a.kind);
      applied.law.assign(kind.data(), kind.size());
      applied.send_stamp_ns = dds::wall_now_ns();
      applied_writer->write(applied);
      node.set_time(m.t);

      // The run ends like the in-process loop's when the state leaves the divergence bound.
      smp.q = truth.q;
      smp.qd = truth.qd;
      smp.theta_hat = truth.theta;  // the plant does not know Θ̂; the monitor checks it
      smp.tau = a.tau;
      if (const char* why = analysis::divergence_reason(smp, bound)) {
        diverged = why;
        spdlog::warn("step {} (t = {:.3f} s): diverged: {}; ending the run", k, m.t, why);
        ++k;
        break;
      }
      if (lockstep && (k + 1) % kAckEvery == 0) {
        truth_writer->wait_for_acknowledgments(2s);
        applied_writer->wait_for_acknowledgments(2s);
      }
      if (std::chrono::steady_clock::now() >= next_report) {
        next_report += 1s;
        publish_stats(k + 1);
      }
    }
    const std::uint64_t done = k;
    if (!lockstep && !node.stop_requested()) {
      // Answers still in flight to the last states: counted (late), not applied — no step left.
      node.sleep_for(std::chrono::nanoseconds(period_ns * policy.max_command_age_steps));
      while (inbox.pop(c, &arrival_end)) loop.answer(c.state_seq, arrival_end, done);
    }
    loop.finish(done);
    if (node.stop_requested()) {
      spdlog::info("stopped at step {} of {}", done, steps);
      publish_stats(done);
      node.set_state(dds::ServiceState::Stopped, "stopped at step " + std::to_string(done));
      return kExitOk;
    }
    // Everything the monitor needs is delivered before "done".
    truth_writer->wait_for_acknowledgments(5s);
    applied_writer->wait_for_acknowledgments(5s);
    publish_stats(done);
    stats_writer->wait_for_acknowledgments(1s);
    node.sleep_for(100ms);  // the counters heartbeat before "done" (keep-last 1 per service)
    const auto& ac = core.arbiter().counters();
    spdlog::info("done: {} steps, {} commands applied, {} hold, {} safe hold ({} episodes), {} rejected, "
                 "{} lost (emulated), {} timeouts; loop p50 {:.0f} us p99 {:.0f} us, {} late, {} lost",
                 done, ac.steps_command, ac.steps_hold, ac.steps_safe_hold, ac.safe_hold_episodes,
                 ac.rejected(), core.commands_lost(), core.timeouts(), loop.latency().quantile_ns(0.5) * 1e-3,
                 loop.latency().quantile_ns(0.99) * 1e-3, loop.late(), loop.lost());
    node.set_state(dds::ServiceState::Stopped, "done");
    while (node.sleep_for(100ms)) {
    }
    return kExitOk;
  } catch (const std::exception& err) {
    node.fail(err.what());
    throw;
  }
}

}  // namespace dcalnet::svc
