// dcalnet watch — attach to a running experiment (before, during or after it starts) and serve
// the live dashboard and a Foxglove endpoint. Read-only.
//
// @system
//   in:   every topic of the topic table on both domains (web::DdsTap: each topic's QoS profile,
//         keep-all history; transient-local heartbeat/status/table/start give a late joiner the
//         current state); each receive thread reads in bursts every --receive-pace-ms (10 ms)
//   out:  HTTP dashboard (--http, default 127.0.0.1:8080; /live WebSocket pushes every 1/30 s),
//         Foxglove foxglove.websocket.v1 (--foxglove, default 127.0.0.1:8765); nothing on DDS
//   rate: 1 kHz per step topic in (typed to the page: JSON only for Foxglove subscribers);
//         decimated to 10 ms min/max buckets for the page
// Another address than loopback needs --allow-remote (and prints a warning): no authentication.
// Keeps the last run on screen until Ctrl-C (or --linger S after the run's services stopped).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdio>
#include <chrono>
#include <csignal>
#include <fstream>
#include <map>
#include <memory>
#include <span>
#include <thread>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "core/exit_codes.hpp"
#include "experiment/experiment.hpp"
#include "subcommand.hpp"
#include "live/run_view.hpp"
#include "web/dds_tap.hpp"
#include "dds/json.hpp"
#include "web/tap_cli.hpp"
#include "web/web_server.hpp"

namespace dcalnet::cli {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Options {
  web::TapCli tap;
  std::string http = "127.0.0.1:8080", foxglove = "127.0.0.1:8765";
  bool allow_remote = false;
  double linger_s = -1.0;  ///< < 0: until Ctrl-C
  std::filesystem::path ports_file;
  double receive_pace_ms = 10.0;
};

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

/// Samples a late Foxglove subscriber is sent first: what the topic's QoS keeps for late joiners.
std::size_t latched_for(const dds::QosProfile& q) {
  if (q.durability != dds::QosProfile::Durability::TransientLocal) return 0;
  if (q.history == dds::QosProfile::History::KeepAll) return 4096;
  return static_cast<std::size_t>(std::max(1, q.history_depth)) * 16;  // per instance, ~16 instances
}

template <class V>
std::span<const double> span(const V& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

/// A copy of a 1 kHz sample for the page: RunView's typed handler, JSON only when asked.
template <class M, bool Applied = false>
struct Typed final : web::LiveSample {
  explicit Typed(const M& msg) : m(msg) {}
  void feed(live::RunView& v, double) const override {
    if constexpr (std::is_same_v<M, dds::JointStateMsg>) v.on_joint_state(m.seq, m.plant_time, m.send_stamp_ns, span(m.q), span(m.qd));
    else if constexpr (std::is_same_v<M, dds::TorqueCommandMsg>) v.on_command(m.seq, m.state_seq, m.send_stamp_ns, span(m.tau), Applied);
    else if constexpr (std::is_same_v<M, dds::ParamEstimateMsg>) v.on_estimate(m.t, span(m.theta_hat), m.law);
    else v.on_truth(m.t, span(m.theta), m.payload_mass, span(m.q), span(m.qd));
  }
  void write_json(std::string& out) const override { dds::append_json(out, m); }
  M m;
};

template <class M, bool Applied = false>
std::shared_ptr<const web::LiveSample> typed(const dds::SampleRef& s) {
  return std::make_shared<const Typed<M, Applied>>(*static_cast<const M*>(s.data));
}

/// The vendor of a writer: the first two bytes of an RTPS GUID prefix are its vendor id.
std::string vendor_of(const dds::Guid& g) {
  if (g[0] == 0x01 && g[1] == 0x10) return "cyclone";
  if (g[0] == 0x01 && g[1] == 0x0f) return "fastdds";
  char b[16];
  std::snprintf(b, sizeof b, "vendor %02x%02x", g[0], g[1]);
  return b;
}

/// A heartbeat: the view reads it as JSON and learns the vendor of the service that wrote it.
struct Heartbeat final : web::LiveSample {
  Heartbeat(nlohmann::json j, std::string v) : msg(std::move(j)), vendor(std::move(v)) {}
  void feed(live::RunView& view, double wall_s) const override {
    view.on_sample("dcalnet/heartbeat", msg, wall_s);
    if (msg.contains("service") && msg["service"].is_string()) view.set_vendor(msg["service"].get<std::string>(), vendor);
  }
  void write_json(std::string& out) const override { out = msg.dump(); }
  nlohmann::json msg;
  std::string vendor;
};

bool all_stopped(const nlohmann::json& state) {
  const auto& s = state.value("services", nlohmann::json::object());
  if (s.empty()) return false;
  for (const auto& [name, v] : s.items())
    if (v.value("state", "") != "Stopped" && v.value("state", "") != "Failed") return false;
  return true;
}

int run(const Options& o) {
  web::TapOptions tap_opt = web::resolve(o.tap);
  // one wake-up of each receive thread per 10 ms instead of one per sample (web::DdsTap)
  tap_opt.receive_pace_s = o.receive_pace_ms * 1e-3;
  web::ServerOptions so;
  so.http = web::parse_endpoint(o.http, "--http");
  if (o.foxglove != "off") so.foxglove = web::parse_endpoint(o.foxglove, "--foxglove");
  else so.foxglove.reset();
  so.allow_remote = o.allow_remote;
  web::WebServer srv(so);
  std::map<std::string, std::uint32_t> channel;
  for (const dds::TopicInfo& t : dds::all_topics()) {
    const dds::QosProfile declared = dds::load_qos_profile(tap_opt.qos_file, std::string(t.qos_profile));
    channel[std::string(t.name)] = srv.add_channel({std::string(t.name), std::string(t.type().name), std::string(t.type().schema),
                                                    std::string(dds::to_string(t.domain)), latched_for(declared)});
  }
  nlohmann::json info = {{"source", "dcalnet watch"},
                         {"backend", dds::to_string(tap_opt.backend)},
                         {"control_domain", tap_opt.control_domain},
                         {"telemetry_domain", tap_opt.telemetry_domain}};
  // the channel of each topic of the tap, looked up by the TopicInfo's address (no string per sample)
  std::map<const dds::TopicInfo*, std::uint32_t> by_topic;
  for (const dds::TopicInfo& t : dds::all_topics()) by_topic[&t] = channel.at(std::string(t.name));
  // from the experiment file: each service's host and vendor as placed, and the torque limit
  // (saturated time on the page)
  if (!o.tap.experiment.empty()) {
    const experiment::Experiment e = experiment::load_experiment(o.tap.experiment);
    nlohmann::json procs = nlohmann::json::object();
    for (const auto& p : e.processes)
      if (p.enabled) procs[p.name] = {{"host", p.host}, {"backend", p.backend.empty() ? e.backend : p.backend}};
    info["processes"] = procs;
    info["experiment"] = e.name;
    std::vector<double> limit(e.scenario.torque_limit.data(), e.scenario.torque_limit.data() + e.scenario.torque_limit.size());
    srv.with_view([limit, dt = e.scenario.control_period](live::RunView& v) { v.set_torque_limit(limit, dt); });
  }
  srv.set_info(info);
  web::DdsTap tap(tap_opt, [&](const dds::TopicInfo& t, const dds::SampleRef& s, const dds::SampleInfo& si) {
    const std::uint32_t ch = by_topic.at(&t);
    const std::string_view name = t.name;
    namespace tp = dds::topics;
    // the 1 kHz topics go to the page typed (no JSON unless a Foxglove client subscribes)
    if (name == tp::joint_state.name) srv.publish(ch, now_ns(), typed<dds::JointStateMsg>(s));
    else if (name == tp::torque_command.name) srv.publish(ch, now_ns(), typed<dds::TorqueCommandMsg, false>(s));
    else if (name == tp::applied_torque.name) srv.publish(ch, now_ns(), typed<dds::TorqueCommandMsg, true>(s));
    else if (name == tp::param_estimate.name) srv.publish(ch, now_ns(), typed<dds::ParamEstimateMsg>(s));
    else if (name == tp::plant_truth.name) srv.publish(ch, now_ns(), typed<dds::PlantTruthMsg>(s));
    else if (name == tp::heartbeat.name) srv.publish(ch, now_ns(), std::make_shared<const Heartbeat>(s.to_json(), vendor_of(si.writer)));
    else srv.publish(ch, now_ns(), s.to_json().dump());
  });
  std::printf("dashboard: %s\nfoxglove: %s\n", srv.dashboard_url().c_str(), srv.foxglove_url().c_str());
  std::fflush(stdout);
  if (!o.ports_file.empty()) {
    const auto tmp = o.ports_file.string() + ".tmp";
    std::ofstream(tmp) << nlohmann::json{{"dashboard", srv.dashboard_url()}, {"foxglove", srv.foxglove_url()}}.dump() << "\n";
    std::filesystem::rename(tmp, o.ports_file);
  }
  spdlog::info("watching domains control {} and telemetry {} ({}); Ctrl-C to stop", tap_opt.control_domain,
               tap_opt.telemetry_domain, dds::to_string(tap_opt.backend));
  std::optional<std::chrono::steady_clock::time_point> done_at;
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (o.linger_s >= 0 && all_stopped(srv.state())) {
      if (!done_at) done_at = std::chrono::steady_clock::now();
      if (std::chrono::steady_clock::now() - *done_at >= std::chrono::duration<double>(o.linger_s)) break;
    }
  }
  const auto st = srv.stats();
  spdlog::info("watch: {} samples, {} dropped for slow clients", st.samples, st.dropped_messages);
  return kExitCompleted;
}

}  // namespace

void register_watch(CLI::App& root, Registry& reg) {
  auto* app = root.add_subcommand("watch", "Serve a live dashboard and a Foxglove endpoint of a running experiment (read-only)");
  auto o = std::make_shared<Options>();
  web::add_tap_options(*app, o->tap);
  app->add_option("--http", o->http, "dashboard address HOST:PORT (port 0: any free port)")->capture_default_str();
  app->add_option("--foxglove", o->foxglove, "Foxglove WebSocket address HOST:PORT, or 'off'")->capture_default_str();
  app->add_flag("--allow-remote", o->allow_remote, "allow a non-loopback address (no authentication: prints a warning)");
  app->add_option("--linger", o->linger_s, "exit this many seconds after every service stopped (default: run until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--receive-pace-ms", o->receive_pace_ms,
                  "let samples queue this long in the socket buffer before each read burst [ms] (0 = wake per sample)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app->add_option("--ports-file", o->ports_file, "write {dashboard, foxglove} URLs as JSON here once listening");
  app->footer(kExitCodeHelp);
  reg.push_back({app, [o] {
                   std::signal(SIGINT, on_signal);
                   std::signal(SIGTERM, on_signal);
                   return run(*o);
                 }});
}

}  // namespace dcalnet::cli
