// bench_table_join — how soon a late-joining controller has its table, on each pair of vendors.
//
// A planner-side writer streams a case-ii table of --rows rows (default 60 000: 60 s at 1 kHz) in
// the services' way (profile table_window: keep-last 32 chunks of 1000 rows) up to the middle of
// the run; a controller-side reader created afterwards fills a TableWindow, and the time from its
// match to "the window holds the look-ahead" (what the controller's Ready waits for) is printed —
// and, for comparison, the same with the whole table kept (profile table, keep-all). Loopback
// only (the repository's transport). Reported, never asserted.
//
//   bench_table_join [--rows 60000] [--domain 150] [--qos deploy/qos/dcalnet.yaml]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

#include "dds/participant.hpp"
#include "loop/table_stream.hpp"
#include "scenario/scenario.hpp"

#ifndef DCALNET_SOURCE_DIR
#error "DCALNET_SOURCE_DIR must point at the source tree"
#endif

namespace {

using namespace dcalnet;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

void run_pair(dds::Backend wb, dds::Backend rb, int domain, const scenario::Scenario& s, const std::string& qos_file,
              const std::string& profile) {
  const dds::QosProfile qos = dds::load_qos_profile(qos_file, profile);
  const loop::TableSource src(s, 1000);
  const auto plan = loop::TableStreamPlan::make(src.total_rows(), 1000, qos);
  // Mid-run: the controller is at the middle of the table; the planner wrote its look-ahead.
  const std::uint64_t at_chunk = plan.streamed() ? plan.total_chunks / 2 : 0;
  const std::uint64_t upto = std::min(plan.total_chunks, at_chunk + plan.look_ahead_chunks);
  auto pw = dds::Participant::create(wb, domain);
  auto w = pw->create_writer<dds::TableChunkMsg>("dcalnet/dcal_table", qos);
  dds::TableChunkMsg c;
  for (std::uint64_t i = 0; i < upto; ++i) {
    src.chunk(i, c);
    if (!w->write(c)) std::fprintf(stderr, "bench_table_join: write of chunk %llu failed\n", static_cast<unsigned long long>(i));
  }
  // The window a controller at `at_chunk` needs before it is Ready.
  const std::uint64_t need = std::min(plan.look_ahead_rows(), src.total_rows() - at_chunk * 1000);
  const auto t0 = Clock::now();
  auto pr = dds::Participant::create(rb, domain);
  auto r = pr->create_reader<dds::TableChunkMsg>("dcalnet/dcal_table", qos);
  std::mutex m;
  loop::TableWindow win(src.table_id(), plan.window_rows());
  double ready_ms = -1.0;
  r->on_data([&](const dds::TableChunkMsg& chunk) {
    std::lock_guard lk(m);
    win.add(chunk);
    if (ready_ms < 0.0 && win.end() - win.begin() >= need && win.has(at_chunk * 1000)) ready_ms = ms_since(t0);
  });
  double match_ms = -1.0;
  while (ms_since(t0) < 30000.0) {
    if (match_ms < 0.0 && r->matched_writers() >= 1) match_ms = ms_since(t0);
    {
      std::lock_guard lk(m);
      if (ready_ms >= 0.0 && match_ms >= 0.0) break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  r.reset();
  std::lock_guard lk(m);
  std::printf("RESULT table_join pair=%s->%s profile=%s rows_needed=%llu match_ms=%.1f ready_ms=%.1f "
              "ready_after_match_ms=%.1f window_rows=%llu\n",
              std::string(dds::to_string(wb)).c_str(), std::string(dds::to_string(rb)).c_str(), profile.c_str(),
              static_cast<unsigned long long>(need), match_ms, ready_ms,
              ready_ms >= 0 && match_ms >= 0 ? ready_ms - match_ms : -1.0,
              static_cast<unsigned long long>(win.end() - win.begin()));
}

}  // namespace

int main(int argc, char** argv) {
  long rows = 60000;
  int domain = 150;
  std::string qos = DCALNET_SOURCE_DIR "/deploy/qos/dcalnet.yaml";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--rows") rows = std::atol(argv[i + 1]);
    else if (a == "--domain") domain = std::atoi(argv[i + 1]);
    else if (a == "--qos") qos = argv[i + 1];
    else { std::fprintf(stderr, "bench_table_join: unknown argument %s\n", a.c_str()); return 2; }
  }
  if (argc % 2 == 0 || rows < 1000) { std::fprintf(stderr, "usage: bench_table_join [--rows N>=1000] [--domain D] [--qos FILE]\n"); return 2; }
  auto s = scenario::load_scenario(DCALNET_SOURCE_DIR "/deploy/scenarios/case2.yaml");
  s.duration = static_cast<double>(rows) * s.control_period;
  const dds::Backend b[] = {dds::Backend::Cyclone, dds::Backend::FastDds};
  int d = domain;
  for (const char* profile : {"table_window", "table"})
    for (auto wb : b)
      for (auto rb : b) run_pair(wb, rb, d++, s, qos, profile);
  return 0;
}
