// dcalnet record — every topic of both domains into one MCAP file (json messages with JSON Schema
// schemas, chunked and indexed), one MCAP message per sample.
//
// @system
//   in:   every topic of the topic table (dds/topics.hpp) on the control and telemetry domains,
//         each with its own QoS profile but keep-all history (web::DdsTap): reliable topics are read
//         by reliable readers that never overwrite; transient-local ones give their history
//   out:  FILE.mcap (web::McapRecorder); nothing on DDS (read-only)
//   rate: what the writers send (1 kHz per step topic); a chunk at least every --flush-s (1 s), so a
//         SIGKILL loses at most that much
// Loss accounting per topic, in the file's metadata ("dcalnet.recording") and printed on exit:
// recorded, received / seq gaps against the writers' own sequence field (seq, counter) per
// writer and instance, the reader's DDS SampleLost count, and samples this process dropped.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/exit_codes.hpp"
#include "subcommand.hpp"
#include "web/dds_tap.hpp"
#include "web/recorder.hpp"
#include "web/tap_cli.hpp"

namespace dcalnet::cli {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Options {
  web::TapCli tap;
  std::filesystem::path out, stats_out;
  std::string compression = "none";
  double duration_s = 0.0, flush_s = 1.0;
};

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

/// The writer's own sequence field of a topic: "seq" or "counter" if its schema has one — except
/// param_estimate_latest, which the monitor writes every 10th estimate (its seq is the estimate's,
/// not a count of its own samples: gaps there are by design).
std::string seq_field(const dds::TopicInfo& topic) {
  if (topic.name == "dcalnet/param_estimate_latest") return "";
  const dds::TypeInfo& t = topic.type();
  const auto s = nlohmann::json::parse(t.schema, nullptr, false);
  if (s.is_discarded() || !s.contains("properties")) return "";
  for (const char* f : {"seq", "counter"})
    if (s["properties"].contains(f)) return f;
  return "";
}

int run(const Options& o) {
  const web::TapOptions tap_opt = web::resolve(o.tap);
  std::vector<web::RecordTopic> topics;
  std::map<std::string, std::size_t> index;
  for (const dds::TopicInfo& t : dds::all_topics()) {
    const std::string domain(dds::to_string(t.domain));
    if (!tap_opt.domains.count(domain)) continue;
    index[std::string(t.name)] = topics.size();
    topics.push_back({std::string(t.name), std::string(t.type().name), std::string(t.type().schema), domain,
                      std::string(t.qos_profile), seq_field(t)});
  }
  web::RecorderOptions ro;
  ro.out = o.out;
  ro.compression = *mcap::compression_from_string(o.compression);
  ro.flush_s = o.flush_s;
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  ro.metadata = {{"backend", std::string(dds::to_string(tap_opt.backend))},
                 {"control_domain", std::to_string(tap_opt.control_domain)},
                 {"telemetry_domain", std::to_string(tap_opt.telemetry_domain)},
                 {"qos_file", tap_opt.qos_file.string()},
                 {"host", host},
                 {"started_ns", std::to_string(now_ns())}};
  // what `dcalnet export` needs to rebuild the run folder (scenario, law, monitor thresholds)
  if (!o.tap.experiment.empty()) ro.metadata["experiment"] = std::filesystem::absolute(o.tap.experiment).lexically_normal().string();
  web::McapRecorder rec(ro, topics);
  web::DdsTap tap(tap_opt, [&](const dds::TopicInfo& t, const dds::SampleRef& s, const dds::SampleInfo& info) {
    web::RecordSample r;
    r.topic = index.at(std::string(t.name));
    r.receive_ns = now_ns();
    r.source_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(0, info.source_timestamp_ns));
    r.stream = dds::to_string(info.writer) + "/" + t.type().key(s.data);
    r.json = s.to_json();
    rec.add(std::move(r));
  });
  spdlog::info("recording {} topics (domains control {}, telemetry {}, {}) into {}", topics.size(), tap_opt.control_domain,
               tap_opt.telemetry_domain, dds::to_string(tap_opt.backend), o.out.string());
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (const auto& tt : tap.topics()) rec.set_dds_lost(index.at(std::string(tt.topic->name)), tt.sample_lost);
    if (o.duration_s > 0 && std::chrono::steady_clock::now() - t0 >= std::chrono::duration<double>(o.duration_s)) break;
  }
  for (const auto& tt : tap.topics()) rec.set_dds_lost(index.at(std::string(tt.topic->name)), tt.sample_lost);
  rec.close();
  std::fputs(rec.report_text().c_str(), stdout);
  std::printf("%s: %llu messages\n", o.out.c_str(), static_cast<unsigned long long>(rec.written()));
  if (!o.stats_out.empty()) std::ofstream(o.stats_out) << rec.report_json().dump(2) << "\n";
  bool lost = false;
  for (const auto& r : rec.report()) lost = lost || r.seq.missing > 0 || r.dds_sample_lost > 0 || r.queue_dropped > 0;
  // Ctrl-C is how a recording normally ends: exit 0, or 4 (degraded) when samples are missing.
  if (lost) spdlog::warn("the recording is missing samples (see the table above and the file's dcalnet.recording metadata)");
  return lost ? kExitDegraded : kExitCompleted;
}

}  // namespace

void register_record(CLI::App& root, Registry& reg) {
  auto* app = root.add_subcommand("record", "Record every topic of a running experiment to MCAP (read-only)");
  auto o = std::make_shared<Options>();
  web::add_tap_options(*app, o->tap);
  app->add_option("--out", o->out, "the MCAP file to write")->required();
  app->add_option("--compression", o->compression, "chunk compression: none, zstd or lz4")
      ->check(CLI::IsMember({"none", "zstd", "lz4"}))
      ->capture_default_str();
  app->add_option("--duration", o->duration_s, "stop after this many seconds (0 = until Ctrl-C)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_option("--flush-s", o->flush_s, "write a chunk at least this often [s] (what a SIGKILL can lose)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--stats-out", o->stats_out, "also write the loss report as JSON to this file");
  reg.push_back({app, [o] {
                   std::signal(SIGINT, on_signal);
                   std::signal(SIGTERM, on_signal);
                   return run(*o);
                 }});
}

}  // namespace dcalnet::cli
