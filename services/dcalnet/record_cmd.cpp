// dcalnet record — every topic of both domains into one MCAP file (json messages with JSON Schema
// schemas, chunked and indexed), one MCAP message per sample.
//
// @system
//   in:   every topic of the topic table (dds/topics.hpp) on the control and telemetry domains,
//         each with its own QoS profile but keep-all history (web::DdsTap): reliable topics are read
//         by reliable readers that never overwrite; transient-local ones give their history;
//         the recorder's own sockets ask --socket-buffer-mb (4 MiB) of receive buffer; reads in
//         bursts (--receive-pace-ms 20; web::DdsTap: what pacing costs and how the services make it
//         lossless)
//   out:  FILE.mcap (web::McapRecorder); nothing on DDS (read-only); --ready-file once every
//         --wait-writers topic has a matched writer (launch --record waits for it before Start)
//   rate: what the writers send (1 kHz per step topic); a chunk at least every --flush-s (1 s), so a
//         SIGKILL loses at most that much
// Loss accounting per topic, in the file's metadata ("dcalnet.recording") and printed on exit:
// recorded, received / seq gaps against the writers' own sequence field (seq, counter) per
// writer and instance, the reader's DDS SampleLost count, samples this process dropped, and —
// from every service's latest dcalnet/service_stats `published` (what its process wrote per
// topic) — published and missing = published − distinct received, which also counts samples lost
// before the first or after the last one received (missing_edges) and samples a keep-last-1
// writer overwrote before this recorder took them. Exit 4 when anything is missing.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/exit_codes.hpp"
#include "subcommand.hpp"
#include "web/dds_tap.hpp"
#include "dds/json.hpp"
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
  std::filesystem::path ready_file;
  int socket_buffer_mb = 4;
  double receive_pace_ms = 20.0;
  std::vector<std::string> wait_writers;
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
  web::TapOptions tap_opt = web::resolve(o.tap);
  // Its own sockets only (the services keep theirs): room for ~1 s of every topic's datagrams, so
  // that a stall of this process (a chunk write, a page fault) does not overflow the kernel buffer.
  tap_opt.socket_receive_buffer_bytes = o.socket_buffer_mb * (1 << 20);
  // Bursts of 20 ms by default: a wake-up per datagram was half the recorder's CPU (perf). The
  // services keep their writers 100 ms after their last samples, so none is still queued here when
  // its writer goes (web::DdsTap).
  tap_opt.receive_pace_s = o.receive_pace_ms * 1e-3;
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
  std::map<const dds::TopicInfo*, std::size_t> by_topic;  // (no string per sample)
  for (const dds::TopicInfo& t : dds::all_topics())
    if (const auto it = index.find(std::string(t.name)); it != index.end()) by_topic[&t] = it->second;
  web::DdsTap tap(tap_opt, [&](const dds::TopicInfo& t, const dds::SampleRef& s, const dds::SampleInfo& info) {
    web::RecordSample r;
    r.topic = by_topic.at(&t);
    r.receive_ns = now_ns();
    r.source_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(0, info.source_timestamp_ns));
    // the writer's id as text, once per writer (snprintf per byte was a visible cost per sample)
    thread_local std::map<dds::Guid, std::string> writer_ids;
    auto w = writer_ids.find(info.writer);
    if (w == writer_ids.end()) w = writer_ids.emplace(info.writer, dds::to_string(info.writer) + "/").first;
    r.stream = w->second + t.type().key(s.data);
    // the 1 kHz types: JSON text straight from the struct (dds::append_json, dds/json.hpp), the rest as JSON values
    const std::string_view name = t.name;
    namespace tp = dds::topics;
    if (name == tp::joint_state.name) {
      const auto& m = *static_cast<const dds::JointStateMsg*>(s.data);
      dds::append_json(r.text, m);
      r.seq = m.seq;
      r.send_stamp_ns = m.send_stamp_ns;
    } else if (name == tp::torque_command.name || name == tp::applied_torque.name) {
      const auto& m = *static_cast<const dds::TorqueCommandMsg*>(s.data);
      dds::append_json(r.text, m);
      r.seq = m.seq;
      r.state_seq = m.state_seq;
      r.send_stamp_ns = m.send_stamp_ns;
    } else if (name == tp::param_estimate.name || name == tp::param_estimate_latest.name) {
      const auto& m = *static_cast<const dds::ParamEstimateMsg*>(s.data);
      dds::append_json(r.text, m);
      r.seq = m.seq;
    } else if (name == tp::plant_truth.name) {
      const auto& m = *static_cast<const dds::PlantTruthMsg*>(s.data);
      dds::append_json(r.text, m);
      r.seq = m.seq;
    } else {
      r.json = s.to_json();
    }
    rec.add(std::move(r));
  });
  spdlog::info("recording {} topics (domains control {}, telemetry {}, {}) into {}", topics.size(), tap_opt.control_domain,
               tap_opt.telemetry_domain, dds::to_string(tap_opt.backend), o.out.string());
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& w : o.wait_writers)
    if (!index.count(w)) throw std::invalid_argument("--wait-writers: '" + w + "' is not a recorded topic (dcalnet topic list)");
  // --ready-file: written once every --wait-writers topic has matched a writer, so that whoever
  // starts the run (launch --record) can wait for it and nothing of the first steps is missed.
  // Matching is seen on the reader's side first; the writers see this reader in the same
  // discovery exchange, a few ms apart: a settle of 0.2 s covers that on loopback.
  bool ready_written = o.ready_file.empty();
  std::optional<std::chrono::steady_clock::time_point> all_matched;
  const auto check_ready = [&] {
    if (ready_written) return;
    std::set<std::string> missing(o.wait_writers.begin(), o.wait_writers.end());
    for (const auto& tt : tap.topics())
      if (tt.matched_writers > 0) missing.erase(std::string(tt.topic->name));
    if (!missing.empty()) return;
    const auto now = std::chrono::steady_clock::now();
    if (!all_matched) all_matched = now;
    if (now - *all_matched < std::chrono::milliseconds(200)) return;
    const auto tmp = o.ready_file.string() + ".tmp";
    std::ofstream(tmp) << "ready\n";
    std::filesystem::rename(tmp, o.ready_file);
    ready_written = true;
  };
  while (!g_stop) {
    check_ready();
    std::this_thread::sleep_for(std::chrono::milliseconds(ready_written ? 100 : 10));
    for (const auto& tt : tap.topics()) rec.set_dds_lost(index.at(std::string(tt.topic->name)), tt.sample_lost);
    if (o.duration_s > 0 && std::chrono::steady_clock::now() - t0 >= std::chrono::duration<double>(o.duration_s)) break;
  }
  for (const auto& tt : tap.topics()) rec.set_dds_lost(index.at(std::string(tt.topic->name)), tt.sample_lost);
  rec.close();
  std::fputs(rec.report_text().c_str(), stdout);
  std::printf("%s: %llu messages\n", o.out.c_str(), static_cast<unsigned long long>(rec.written()));
  if (!o.stats_out.empty()) std::ofstream(o.stats_out) << rec.report_json().dump(2) << "\n";
  bool lost = false;
  for (const auto& r : rec.report()) lost = lost || r.seq.missing > 0 || r.missing > 0 || r.dds_sample_lost > 0 || r.queue_dropped > 0;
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
  app->add_option("--socket-buffer-mb", o->socket_buffer_mb,
                  "receive buffer of the recorder's own sockets [MiB] (capped by net.core.rmem_max)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app->add_option("--receive-pace-ms", o->receive_pace_ms,
                  "let samples queue this long in the socket buffer before each read burst [ms] (0 = wake per sample: "
                  "more CPU; > 0 can lose the last samples of a writer that exits sooner than that after them)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app->add_option("--ready-file", o->ready_file,
                  "create this file once every --wait-writers topic has a matched writer (for a launcher)");
  app->add_option("--wait-writers", o->wait_writers, "topics (comma-separated) --ready-file waits for")
      ->delimiter(',');
  reg.push_back({app, [o] {
                   std::signal(SIGINT, on_signal);
                   std::signal(SIGTERM, on_signal);
                   return run(*o);
                 }});
}

}  // namespace dcalnet::cli
