// wire_peer — one end of the wire-loss tests (test_wire_loss.cpp): a DDS participant alone in its
// namespace host (so it has participant index 0, and its user traffic goes to the RTPS port
// 7411 + 250·domain), writing or reading numbered JointStateMsg samples on a topic of its own.
//
//   wire_peer ROLE VENDOR DOMAIN TRANSPORT_YAML QOS_FILE PROFILE N PERIOD_US SECONDS READY_FILE
//     ROLE     pub: once a reader matched and READY_FILE exists (the reader's side has matched too:
//                   ENVIRONMENT.md pitfall 7, a writer can match well before the remote reader
//                   does, and a volatile writer sends nothing to a reader not yet matched), writes
//                   samples seq = 0 … N−1, one every PERIOD_US µs, then (reliable) waits up to 10 s
//                   for their acknowledgement; then creates READY_FILE.done
//              sub: creates READY_FILE once its reader matched the writer; reads until all N
//                   distinct seqs came, or 1 s after READY_FILE.done appeared (the writer is done:
//                   a repair still in flight has had 1 s), or SECONDS passed — never on a silence
//                   alone (a starved writer on a loaded machine is not a finished one)
//     PROFILE  a profile of QOS_FILE (deploy/qos/dcalnet.yaml: `telemetry` is best-effort, `truth`
//              the reliable keep-last 1000 of the plant's truth and applied torque)
// The reader takes each sample in the driver's data handler as it arrives: its history never
// overwrites one, so what it misses is what the wire (or a reliable writer's history) lost.
// Prints one JSON line: pub {"written", "matched"}; sub {"received", "distinct", "duplicates",
// "matched", "first_seq", "last_seq"}. Exit 0 when the role's goal was met (pub: all written; sub:
// at least one sample), 1 when not, 2 on bad arguments.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"
#include "dds/qos.hpp"
#include "dds/transport.hpp"

using namespace dcalnet;
using Clock = std::chrono::steady_clock;

namespace {
constexpr const char* kTopic = "dcalnet/wire_probe";
}

int main(int argc, char** argv) {
  if (argc != 11) {
    std::fprintf(stderr,
                 "usage: wire_peer pub|sub VENDOR DOMAIN TRANSPORT_YAML QOS_FILE PROFILE N PERIOD_US SECONDS READY_FILE\n");
    return 2;
  }
  const std::string role = argv[1];
  const std::filesystem::path ready = argv[10];
  const auto backend = dds::backend_from_string(argv[2]);
  int domain = 0, n = 0, period_us = 0;
  double seconds = 0;
  dds::TransportConfig transport;
  dds::QosProfile qos;
  try {
    domain = std::stoi(argv[3]);
    transport = dds::load_transport(argv[4]);
    qos = dds::load_qos_profile(argv[5], argv[6]);
    n = std::stoi(argv[7]);
    period_us = std::stoi(argv[8]);
    seconds = std::stod(argv[9]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wire_peer: %s\n", e.what());
    return 2;
  }
  if (!backend || n <= 0 || period_us < 0 || !(seconds > 0) || (role != "pub" && role != "sub")) {
    std::fprintf(stderr, "wire_peer: bad argument (vendor '%s', role '%s', N %d)\n", argv[2], role.c_str(), n);
    return 2;
  }
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  auto p = dds::Participant::create(*backend, domain, transport);
  if (role == "pub") {
    auto w = p->create_writer<dds::JointStateMsg>(kTopic, qos);
    while ((w->matched_readers() < 1 || !std::filesystem::exists(ready)) && Clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const int matched = w->matched_readers();
    int written = 0;
    if (matched >= 1 && std::filesystem::exists(ready)) {
      dds::JointStateMsg m;
      m.robot_id = 1;
      m.q.setConstant(2, 0.5);
      m.qd.setConstant(2, -0.25);
      auto next = Clock::now();
      for (int i = 0; i < n; ++i) {
        m.seq = static_cast<std::uint64_t>(i);
        m.plant_time = 1e-3 * i;
        if (w->write(m)) ++written;
        next += std::chrono::microseconds(period_us);
        std::this_thread::sleep_until(next);
      }
      if (qos.reliability == dds::QosProfile::Reliability::Reliable) w->wait_for_acknowledgments(std::chrono::seconds(10));
    }
    std::ofstream(ready.string() + ".done") << written << "\n";
    std::printf("{\"written\": %d, \"matched\": %d}\n", written, matched);
    std::fflush(stdout);
    w.reset();
    return written == n ? 0 : 1;
  }
  auto r = p->create_reader<dds::JointStateMsg>(kTopic, qos);
  std::mutex mu;
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(n), 0);
  long received = 0, distinct = 0, duplicates = 0, foreign = 0;
  long long first = -1, last = -1;
  r->on_data([&](const dds::JointStateMsg& s) {
    std::lock_guard lk(mu);
    ++received;
    if (s.seq >= static_cast<std::uint64_t>(n)) {
      ++foreign;
      return;
    }
    if (first < 0) first = static_cast<long long>(s.seq);
    last = static_cast<long long>(s.seq);
    if (seen[s.seq]++) ++duplicates;
    else ++distinct;
  });
  int matched = 0;
  std::optional<Clock::time_point> done_seen;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    matched = std::max(matched, r->matched_writers());
    if (matched >= 1 && !std::filesystem::exists(ready)) std::ofstream(ready) << "matched\n";
    std::lock_guard lk(mu);
    if (distinct == n || Clock::now() >= deadline) break;
    if (!done_seen && std::filesystem::exists(ready.string() + ".done")) done_seen = Clock::now();
    if (done_seen && Clock::now() - *done_seen > std::chrono::seconds(1)) break;
  }
  r->on_data(nullptr);
  std::lock_guard lk(mu);
  std::printf("{\"received\": %ld, \"distinct\": %ld, \"duplicates\": %ld, \"foreign\": %ld, \"matched\": %d, "
              "\"first_seq\": %lld, \"last_seq\": %lld}\n",
              received, distinct, duplicates, foreign, matched, first, last);
  std::fflush(stdout);
  return received > 0 ? 0 : 1;
}
