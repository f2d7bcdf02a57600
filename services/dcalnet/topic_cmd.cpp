// dcalnet topic list | echo TOPIC | hz TOPIC — look inside a running system from a terminal, as
// `ros2 topic` does. Read-only.
//
// @system
//   in:   list: every topic of the table (discovery: the writers each reader matched within --wait);
//         echo/hz: the one topic (web::DdsTap, its QoS profile with keep-all history)
//   out:  stdout only — echo: one sample per line as JSON (default) or YAML documents; hz: once a
//         second the rate over the last --window samples and its jitter (period standard deviation,
//         min, max), by arrival time and by the writers' source timestamps
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <deque>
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

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Options {
  web::TapCli tap;
  std::string topic;
  double wait_s = 2.0;
  std::string format = "json";
  std::uint64_t count = 0;
  std::size_t window = 1000;
  double duration_s = 0.0;
};

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void emit_yaml(YAML::Emitter& y, const nlohmann::json& j) {
  if (j.is_object()) {
    y << YAML::BeginMap;
    for (const auto& [k, v] : j.items()) {
      y << YAML::Key << k << YAML::Value;
      emit_yaml(y, v);
    }
    y << YAML::EndMap;
  } else if (j.is_array()) {
    const bool flat = std::all_of(j.begin(), j.end(), [](const auto& x) { return x.is_primitive(); });
    y << (flat ? YAML::Flow : YAML::Block) << YAML::BeginSeq;
    for (const auto& v : j) emit_yaml(y, v);
    y << YAML::EndSeq;
  } else if (j.is_string()) {
    y << YAML::DoubleQuoted << j.get<std::string>();
  } else if (j.is_null()) {
    y << YAML::Null;
  } else {
    y << j.dump();  // numbers and booleans exactly as JSON writes them
  }
}

const dds::TopicInfo& topic_or_throw(const std::string& name) {
  const dds::TopicInfo* t = dds::find_topic(name);
  if (!t) {
    std::string known;
    for (const auto& x : dds::all_topics()) known += (known.empty() ? "" : ", ") + std::string(x.name);
    throw std::invalid_argument("topic = '" + name + "': not in the topic table (" + known + ")");
  }
  return *t;
}

int list(const Options& o) {
  web::TapOptions t = web::resolve(o.tap);
  web::DdsTap tap(t, [](const dds::TopicInfo&, const dds::SampleRef&, const dds::SampleInfo&) {});
  std::this_thread::sleep_for(std::chrono::duration<double>(o.wait_s));  // discovery
  std::printf("%-32s %-22s %-10s %-18s %s\n", "topic", "type", "domain", "qos", "writers");
  for (const auto& x : tap.topics())
    std::printf("%-32s %-22s %-10s %-18s %d\n", std::string(x.topic->name).c_str(), std::string(x.topic->type().name).c_str(),
                std::string(dds::to_string(x.topic->domain)).c_str(), std::string(x.topic->qos_profile).c_str(), x.matched_writers);
  return kExitCompleted;
}

int echo(const Options& o) {
  web::TapOptions t = web::resolve(o.tap);
  const dds::TopicInfo& ti = topic_or_throw(o.topic);
  t.topics = {o.topic};
  t.domains = {std::string(dds::to_string(ti.domain))};
  std::mutex m;
  std::uint64_t n = 0;
  web::DdsTap tap(t, [&](const dds::TopicInfo&, const dds::SampleRef& s, const dds::SampleInfo&) {
    std::lock_guard lk(m);
    if (o.count && n >= o.count) return;
    const nlohmann::json j = s.to_json();
    if (o.format == "yaml") {
      YAML::Emitter y;
      emit_yaml(y, j);
      std::printf("---\n%s\n", y.c_str());
    } else {
      std::printf("%s\n", j.dump().c_str());
    }
    std::fflush(stdout);
    if (++n == o.count) g_stop = true;
  });
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop && (o.duration_s <= 0 || std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(o.duration_s)))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return kExitCompleted;
}

struct Rate {
  double hz = 0, mean_ms = 0, std_ms = 0, min_ms = 0, max_ms = 0;
};
Rate rate_of(const std::deque<std::int64_t>& ts) {
  Rate r;
  if (ts.size() < 2) return r;
  std::vector<double> d;
  for (std::size_t i = 1; i < ts.size(); ++i) d.push_back(static_cast<double>(ts[i] - ts[i - 1]) * 1e-6);
  double s = 0;
  for (double x : d) s += x;
  r.mean_ms = s / static_cast<double>(d.size());
  double v = 0;
  for (double x : d) v += (x - r.mean_ms) * (x - r.mean_ms);
  r.std_ms = std::sqrt(v / static_cast<double>(d.size()));
  r.min_ms = *std::min_element(d.begin(), d.end());
  r.max_ms = *std::max_element(d.begin(), d.end());
  r.hz = r.mean_ms > 0 ? 1e3 / r.mean_ms : 0;
  return r;
}

int hz(const Options& o) {
  web::TapOptions t = web::resolve(o.tap);
  const dds::TopicInfo& ti = topic_or_throw(o.topic);
  t.topics = {o.topic};
  t.domains = {std::string(dds::to_string(ti.domain))};
  std::mutex m;
  std::deque<std::int64_t> arrival, source;
  std::uint64_t total = 0;
  web::DdsTap tap(t, [&](const dds::TopicInfo&, const dds::SampleRef&, const dds::SampleInfo& i) {
    std::lock_guard lk(m);
    arrival.push_back(now_ns());
    source.push_back(i.source_timestamp_ns);
    while (arrival.size() > o.window) arrival.pop_front(), source.pop_front();
    ++total;
  });
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop && (o.duration_s <= 0 || std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(o.duration_s))) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    std::lock_guard lk(m);
    const Rate a = rate_of(arrival), s = rate_of(source);
    if (arrival.size() < 2) {
      std::printf("%s: no samples yet (%llu)\n", o.topic.c_str(), static_cast<unsigned long long>(total));
    } else {
      std::printf("%s: %.2f Hz over %zu  period %.3f ms, jitter (std) %.3f ms, min %.3f, max %.3f  | source stamps: %.2f Hz, jitter %.3f ms\n",
                  o.topic.c_str(), a.hz, arrival.size(), a.mean_ms, a.std_ms, a.min_ms, a.max_ms, s.hz, s.std_ms);
    }
    std::fflush(stdout);
  }
  return kExitCompleted;
}

}  // namespace

void register_topic(CLI::App& root, Registry& reg) {
  auto* app = root.add_subcommand("topic", "Topics of a running system: list, echo TOPIC, hz TOPIC (read-only)");
  app->require_subcommand(1);
  app->footer(kExitCodeHelp);
  auto o = std::make_shared<Options>();
  auto* l = app->add_subcommand("list", "every topic: type, domain, QoS profile, writers discovered");
  web::add_tap_options(*l, o->tap);
  l->add_option("--wait", o->wait_s, "seconds of discovery before listing")->check(CLI::NonNegativeNumber)->capture_default_str();
  auto* e = app->add_subcommand("echo", "print each sample of TOPIC");
  web::add_tap_options(*e, o->tap, false);
  e->add_option("topic", o->topic, "e.g. dcalnet/heartbeat")->required();
  e->add_option("--format", o->format, "json (one line per sample) or yaml")->check(CLI::IsMember({"json", "yaml"}))->capture_default_str();
  e->add_option("--count", o->count, "stop after N samples (0 = until Ctrl-C)");
  e->add_option("--duration", o->duration_s, "stop after S seconds (0 = until Ctrl-C)")->check(CLI::NonNegativeNumber);
  auto* h = app->add_subcommand("hz", "rate and jitter of TOPIC, once a second");
  web::add_tap_options(*h, o->tap, false);
  h->add_option("topic", o->topic, "e.g. dcalnet/joint_state")->required();
  h->add_option("--window", o->window, "samples the rate is computed over")->check(CLI::PositiveNumber)->capture_default_str();
  h->add_option("--duration", o->duration_s, "stop after S seconds (0 = until Ctrl-C)")->check(CLI::NonNegativeNumber);
  reg.push_back({app, [o, l, e, h] {
                   std::signal(SIGINT, on_signal);
                   std::signal(SIGTERM, on_signal);
                   if (l->parsed()) return list(*o);
                   if (e->parsed()) return echo(*o);
                   if (h->parsed()) return hz(*o);
                   return kExitBadInput;
                 }});
}

}  // namespace dcalnet::cli
