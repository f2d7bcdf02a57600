// dds_probe — publishes or subscribes deterministic samples of one dcalnet topic type through the
// DDS adapter, for cross-process and cross-vendor tests.
//
//   dds_probe pub --backend cyclone --type JointStateMsg --domain 100 --topic t --count 50
//   dds_probe sub --backend fastdds --type JointStateMsg --domain 100 --topic t --count 50
//
// pub writes samples 0..count-1 (probe_samples.hpp), touches --ready-file once all are written,
// then waits for a reader, for its acknowledgements, and for it to leave (the subscriber exits
// when done) or for --stop-file to appear, so the data outlives the publisher's work. (A Fast DDS
// writer notices a Cyclone reader's exit only when Cyclone's 10 s participant lease expires: the
// tests create the stop file once the subscriber has exited.) Volatile profiles wait for a reader
// before writing.
// sub takes (--mode poll) or listens (--mode listen) until it has count samples, checks that every
// index arrived exactly once, bit-identical to what pub generated, in order per key (and globally
// for --table-rows, one instance), and exits 0; 1 on a wrong sample, 2 on timeout, 3 on error.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"
#include "probe_samples.hpp"

namespace dds = dcalnet::dds;
namespace probe = dcalnet::dds::probe;
using namespace std::chrono_literals;

namespace {

struct Options {
  std::string role, backend = "cyclone", type, topic, qos_file, profile = "roundtrip", ready_file;
  std::string stop_file;
  std::string mode = "poll";
  int domain = 0;
  std::uint64_t count = 0;
  int timeout_ms = 30000;
  int batch_ms = 0, period_us = 0;
  probe::TableShape shape;
};

void print_event(const char* who, const dds::Event& e) {
  std::printf("%s event: %.*s count=%d%s%s\n", who, static_cast<int>(to_string(e.kind).size()),
              to_string(e.kind).data(), e.count, e.policy.empty() ? "" : " policy=", e.policy.c_str());
  std::fflush(stdout);
}

template <class T>
std::uint64_t index_of(const T& s, const probe::TableShape& shape) {
  if constexpr (std::is_same_v<T, dds::TableChunkMsg>)
    return s.first_row / (shape.rows_per_chunk != 0 ? shape.rows_per_chunk : 1000);
  else
    return probe::index_of(s);
}

template <class T>
int publish(dds::Participant& p, const Options& o, const dds::QosProfile& qos) {
  auto w = p.create_writer<T>(o.topic, qos);
  std::atomic<bool> ever_matched{false};  // a fast reader may come and go before we look
  w->on_event([&](const dds::Event& e) {
    if (e.kind == dds::Event::Kind::PublicationMatched && e.count > 0) ever_matched = true;
    print_event("pub", e);
  });
  const auto timeout = std::chrono::milliseconds(o.timeout_ms);
  // --period-us: a stream (one sample per period) to a reader that is there, as the services write
  const bool wait_first = qos.durability == dds::QosProfile::Durability::Volatile || o.period_us > 0;
  if (wait_first && !w->wait_for_readers(1, timeout)) {
    std::printf("pub: no reader matched within %d ms\n", o.timeout_ms);
    return 2;
  }
  for (std::uint64_t i = 0; i < o.count; ++i) {
    if (!w->write(probe::make_sample<T>(i, o.shape))) {
      std::printf("pub: write %llu failed\n", static_cast<unsigned long long>(i));
      return 3;
    }
    if (o.period_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(o.period_us));
  }
  std::printf("pub: wrote %llu samples\n", static_cast<unsigned long long>(o.count));
  std::fflush(stdout);
  if (!o.ready_file.empty()) std::ofstream(o.ready_file) << "written\n";
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto stopped = [&] { return !o.stop_file.empty() && std::filesystem::exists(o.stop_file); };
  while (!ever_matched && w->matched_readers() < 1 && !stopped()) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::printf("pub: no reader matched within %d ms\n", o.timeout_ms);
      return 2;
    }
    std::this_thread::sleep_for(2ms);
  }
  // Acknowledged, or the harness saw the subscriber finish (a reader that exits right after its
  // last sample may leave a Fast DDS writer waiting for an ACKNACK until the reader's lease ends).
  bool acked = false;
  while (!(acked = w->wait_for_acknowledgments(50ms)) && !stopped()) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::printf("pub: not acknowledged within %d ms\n", o.timeout_ms);
      return 2;
    }
  }
  std::printf("pub: %s\n", acked ? "acknowledged" : "stop file seen before the last acknowledgement");
  while (w->matched_readers() > 0 && !stopped()) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::printf("pub: reader still there after %d ms\n", o.timeout_ms);
      return 2;
    }
    std::this_thread::sleep_for(5ms);
  }
  std::printf("pub: reader left or stop file seen\n");
  return 0;
}

template <class T>
int subscribe(dds::Participant& p, const Options& o, const dds::QosProfile& qos) {
  auto r = p.create_reader<T>(o.topic, qos);
  r->on_event([](const dds::Event& e) { print_event("sub", e); });

  std::mutex m;
  std::condition_variable cv;
  std::vector<T> got;
  got.reserve(o.count);
  if (o.mode == "listen") {
    r->on_data([&](const T& s) {
      std::lock_guard lock(m);
      got.push_back(s);
      cv.notify_all();
    });
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(o.timeout_ms);
  for (;;) {
    if (o.mode == "poll") {
      T s;
      bool any = false;
      while (r->take(s)) {
        got.push_back(s);
        any = true;
      }
      if (got.size() >= o.count) break;
      if (std::chrono::steady_clock::now() > deadline) break;
      if (!any) std::this_thread::sleep_for(1ms);
    } else {
      std::unique_lock lock(m);
      if (cv.wait_until(lock, deadline, [&] { return got.size() >= o.count; })) break;
      break;  // timeout
    }
  }
  // Stop the listener before reading `got` without the lock.
  if (o.mode == "listen") r->on_data([](const T&) {});
  std::lock_guard lock(m);

  int wrong = 0;
  std::vector<bool> seen(o.count, false);
  std::map<std::string, std::uint64_t> last_per_key;
  std::uint64_t expect_next = 0;
  const bool global_order = o.shape.rows_per_chunk != 0;
  for (const T& s : got) {
    const std::uint64_t i = index_of(s, o.shape);
    std::string problem;
    if (i >= o.count) {
      problem = "unexpected index";
    } else if (seen[i]) {
      problem = "duplicate";
    } else if (auto d = probe::diff(probe::make_sample<T>(i, o.shape), s)) {
      problem = "differs: " + *d;
    } else {
      const std::string key = probe::key_of(s);
      auto it = last_per_key.find(key);
      if (it != last_per_key.end() && it->second > i) problem = "out of order for its key";
      last_per_key[key] = i;
      if (global_order && i != expect_next) problem = "out of order (expected " + std::to_string(expect_next) + ")";
      expect_next = i + 1;
    }
    if (i < o.count) seen[i] = true;
    if (!problem.empty() && wrong++ < 10)
      std::printf("sub: sample %llu: %s\n", static_cast<unsigned long long>(i), problem.c_str());
  }
  std::uint64_t missing = 0;
  for (bool b : seen) missing += b ? 0 : 1;
  std::printf("sub: received %zu samples, %llu missing, %d wrong\n", got.size(),
              static_cast<unsigned long long>(missing), wrong);
  if (wrong > 0) return 1;
  if (missing > 0) return 2;
  std::printf("sub: all %llu samples identical\n", static_cast<unsigned long long>(o.count));
  return 0;
}

template <class T>
int run(const Options& o) {
  const auto backend = dds::backend_from_string(o.backend);
  if (!backend) throw std::invalid_argument("--backend '" + o.backend + "': expected cyclone or fastdds");
  const dds::QosProfile qos = dds::load_qos_profile(o.qos_file, o.profile);
  dds::TransportConfig transport;
  transport.write_batch_ms = o.batch_ms;
  auto p = dds::Participant::create(*backend, o.domain, transport);
  return o.role == "pub" ? publish<T>(*p, o, qos) : subscribe<T>(*p, o, qos);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dcalnet DDS probe: deterministic publisher/subscriber of every topic type"};
  Options o;
  app.add_option("role", o.role, "pub | sub")->required()->check(CLI::IsMember({"pub", "sub"}));
  app.add_option("--backend", o.backend, "cyclone | fastdds")->check(CLI::IsMember({"cyclone", "fastdds"}));
  // Every topic type of the IDL, by its C++ name (e.g. JointStateMsg).
  std::map<std::string, std::function<int(const Options&)>> types;
#define DCALNET_PROBE_TYPE(T) types.emplace(#T, run<dds::T>);
  DCALNET_DDS_TOPIC_TYPES(DCALNET_PROBE_TYPE)
#undef DCALNET_PROBE_TYPE
  std::vector<std::string> type_names;
  for (const auto& [name, f] : types) type_names.push_back(name);
  app.add_option("--type", o.type, "topic type")->required()->check(CLI::IsMember(type_names));
  app.add_option("--domain", o.domain, "DDS domain id")->required()->check(CLI::Range(0, 232));
  app.add_option("--topic", o.topic, "topic name")->required();
  app.add_option("--qos", o.qos_file, "QoS YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--profile", o.profile, "QoS profile in that file");
  app.add_option("--count", o.count, "samples (ignored with --table-rows)");
  app.add_option("--table-rows", o.shape.total_rows, "TableChunkMsg: a fixed table of this many rows");
  app.add_option("--rows-per-chunk", o.shape.rows_per_chunk, "TableChunkMsg: rows per chunk");
  app.add_option("--n", o.shape.n, "TableChunkMsg: joints");
  app.add_option("--r", o.shape.r, "TableChunkMsg: parameters");
  app.add_option("--ready-file", o.ready_file, "pub: file written once every sample is written");
  app.add_option("--stop-file", o.stop_file, "pub: exit (once acknowledged) when this file exists");
  app.add_option("--timeout-ms", o.timeout_ms, "give up after this long");
  app.add_option("--batch-ms", o.batch_ms, "pub: write batching period (TransportConfig::write_batch_ms)")
      ->check(CLI::Range(0, 1000));
  app.add_option("--period-us", o.period_us, "pub: wait for a reader, then write one sample per period")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--mode", o.mode, "sub: poll | listen")->check(CLI::IsMember({"poll", "listen"}));
  CLI11_PARSE(app, argc, argv);
  if (o.shape.total_rows > 0) {
    if (o.type != "TableChunkMsg" || o.shape.rows_per_chunk == 0) {
      std::cerr << "--table-rows needs --type TableChunkMsg and --rows-per-chunk > 0\n";
      return 3;
    }
    o.count = probe::chunk_count(o.shape);
  }
  try {
    return types.at(o.type)(o);
  } catch (const std::exception& e) {
    std::printf("%s: error: %s\n", o.role.c_str(), e.what());
    return 3;
  }
}
