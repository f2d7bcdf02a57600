// dcalnet node list — the services of a running system, as `ros2 node list` shows nodes: each
// service's state, pid, time and heartbeat count (heartbeats), its participant (the writer's
// DDS GUID prefix: one per process and domain, from discovery) and its counters (ServiceStats).
// Read-only.
//
// @system
//   in:   dcalnet/heartbeat, dcalnet/service_stats (telemetry domain; transient-local: the current
//         state arrives at once), waiting --wait seconds
//   out:  stdout: one line per service (JSON lines with --json)
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/exit_codes.hpp"
#include "subcommand.hpp"
#include "web/dds_tap.hpp"
#include "web/tap_cli.hpp"

namespace dcalnet::cli {

namespace {

struct Options {
  web::TapCli tap;
  double wait_s = 2.0;
  bool json = false;
};

int list(const Options& o) {
  web::TapOptions t = web::resolve(o.tap);
  t.domains = {"telemetry"};
  t.topics = {"dcalnet/heartbeat", "dcalnet/service_stats"};
  std::mutex m;
  std::map<std::string, nlohmann::json> nodes;
  web::DdsTap tap(t, [&](const dds::TopicInfo& ti, const dds::SampleRef& s, const dds::SampleInfo& info) {
    const nlohmann::json j = s.to_json();
    const std::string svc = j.value("service", "?");
    std::lock_guard lk(m);
    auto& n = nodes[svc];
    if (ti.name == "dcalnet/heartbeat") {
      n["state"] = j.value("state", nlohmann::json());
      n["pid"] = j.value("pid", 0);
      n["t"] = j.value("t", 0.0);
      n["heartbeats"] = j.value("counter", 0);
      n["detail"] = j.value("detail", "");
      const std::string guid = dds::to_string(info.writer);
      n["participant"] = guid.substr(0, guid.find('|'));
    } else {
      n["stats"] = j;
    }
  });
  std::this_thread::sleep_for(std::chrono::duration<double>(o.wait_s));
  std::lock_guard lk(m);
  if (nodes.empty()) {
    std::printf("no services seen on telemetry domain %d within %.1f s\n", t.telemetry_domain, o.wait_s);
    return kExitCompleted;
  }
  if (!o.json) std::printf("%-12s %-9s %8s %10s %10s  %-26s %s\n", "service", "state", "pid", "t [s]", "heartbeats", "participant", "detail");
  for (const auto& [name, n] : nodes) {
    if (o.json) {
      nlohmann::json j = n;
      j["service"] = name;
      std::printf("%s\n", j.dump().c_str());
      continue;
    }
    const auto state = n.value("state", nlohmann::json());
    std::printf("%-12s %-9s %8d %10.3f %10llu  %-26s %s\n", name.c_str(), state.is_string() ? state.get<std::string>().c_str() : state.dump().c_str(),
                n.value("pid", 0), n.value("t", 0.0), static_cast<unsigned long long>(n.value("heartbeats", 0ull)),
                n.value("participant", "").c_str(), n.value("detail", "").c_str());
  }
  return kExitCompleted;
}

}  // namespace

void register_node(CLI::App& root, Registry& reg) {
  auto* app = root.add_subcommand("node", "Services of a running system: node list (read-only)");
  app->require_subcommand(1);
  app->footer(kExitCodeHelp);
  auto o = std::make_shared<Options>();
  auto* l = app->add_subcommand("list", "each service: state, pid, time, heartbeats, participant, counters");
  web::add_tap_options(*l, o->tap, false);
  l->add_option("--wait", o->wait_s, "seconds to listen before listing")->check(CLI::NonNegativeNumber)->capture_default_str();
  l->add_flag("--json", o->json, "one JSON object per service");
  reg.push_back({app, [o] { return list(*o); }});
}

}  // namespace dcalnet::cli
