// The service kit's pure parts (label `unit`, no DDS socket): the Outbox that takes telemetry off
// the loop's critical path (order kept, nothing lost when full, flush), and the realtime knobs
// (a refused knob is a warning, the report says what holds).
#include <sched.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "svc/outbox.hpp"
#include "svc/realtime.hpp"

namespace dcalnet {
namespace {

using namespace std::chrono_literals;

/// A writer that records what it is given, and can be made slow.
class FakeWriter final : public dds::Writer<dds::PlantTruthMsg> {
 public:
  bool write(const dds::PlantTruthMsg& s) override {
    if (slow_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(slow_us.load()));
    std::lock_guard lk(m);
    seqs.push_back(s.seq);
    return true;
  }
  int matched_readers() const override { return 1; }
  bool wait_for_readers(int, std::chrono::milliseconds) const override { return true; }
  void on_event(dds::EventHandler) override {}
  dds::QosProfile effective_qos() const override { return {}; }
  bool wait_for_acknowledgments(std::chrono::milliseconds d) override {
    ++ack_waits;
    if (!never_acked) return true;
    std::this_thread::sleep_for(d);  // a reader that never acknowledges (gone, or stalled)
    return false;
  }
  std::vector<std::uint64_t> written() {
    std::lock_guard lk(m);
    return seqs;
  }
  std::atomic<int> slow_us{0};
  std::atomic<int> ack_waits{0};
  std::atomic<bool> never_acked{false};

 private:
  std::mutex m;
  std::vector<std::uint64_t> seqs;
};

TEST(Outbox, WritesEverySampleInOrder) {
  FakeWriter w;
  {
    svc::Outbox<dds::PlantTruthMsg> box(w, 64);
    dds::PlantTruthMsg m;
    for (std::uint64_t k = 0; k < 1000; ++k) {
      m.seq = k;
      box.post(m);
    }
    ASSERT_TRUE(box.flush(5s));  // bounded by a loaded machine's scheduling, not the mechanism
    EXPECT_EQ(box.posted(), 1000u);
    EXPECT_EQ(box.written(), 1000u);
    EXPECT_EQ(w.ack_waits.load(), 1);  // flush, and only flush, waits for acknowledgments
  }
  const auto got = w.written();
  ASSERT_EQ(got.size(), 1000u);
  for (std::uint64_t k = 0; k < got.size(); ++k) ASSERT_EQ(got[k], k);
}

TEST(Outbox, AFullRingHoldsThePosterBackAndLosesNothing) {
  FakeWriter w;
  w.slow_us = 200;  // the writer is slower than the poster: the 8-slot ring fills
  {
    svc::Outbox<dds::PlantTruthMsg> box(w, 8);
    dds::PlantTruthMsg m;
    for (std::uint64_t k = 0; k < 200; ++k) {
      m.seq = k;
      box.post(m);
    }
    EXPECT_GT(box.blocked(), 0u);
    // Destroyed without flush: what it holds is still written.
  }
  const auto got = w.written();
  ASSERT_EQ(got.size(), 200u);
  for (std::uint64_t k = 0; k < got.size(); ++k) ASSERT_EQ(got[k], k);
}

// A stop path waiting for acknowledgments that never come ends when told to (a service's
// on_deactivate gives up on the launcher's SIGTERM: svc::stop_signals() grew), not at its timeout
// — so a service never outlives the launcher's term grace waiting on a reader.
TEST(Outbox, AFlushGivesUpWhenToldAndSaysItWasNotAcknowledged) {
  FakeWriter w;
  w.never_acked = true;
  svc::Outbox<dds::PlantTruthMsg> box(w, 16);
  dds::PlantTruthMsg m;
  box.post(m);
  // Without a give-up, the timeout bounds it; unacknowledged is false.
  EXPECT_FALSE(box.flush(50ms));
  EXPECT_EQ(box.written(), 1u) << "the sample itself was written";
  const int before = w.ack_waits.load();
  int asked = 0;
  // Asked after each 20 ms slice of acknowledgment waiting: the third answer is "give up".
  EXPECT_FALSE(box.flush(std::chrono::hours(1), [&] { return ++asked >= 3; }));
  EXPECT_EQ(w.ack_waits.load() - before, 3);
}

TEST(Realtime, TheReportSaysWhatHoldsAndRefusalsAreWarnings) {
  // The default: nothing asked, nothing done.
  const auto none = svc::apply_realtime({});
  EXPECT_FALSE(none.applied.any());
  EXPECT_TRUE(none.warnings.empty());
  EXPECT_EQ(svc::to_string(none.applied), "default");
  // Affinity to the CPU this test runs on is always possible; a CPU that does not exist is not,
  // and is a warning naming it, not a failure.
  const int here = ::sched_getcpu();
  ASSERT_GE(here, 0);
  cpu_set_t before;
  ASSERT_EQ(::sched_getaffinity(0, sizeof before, &before), 0);
  svc::RealtimeSettings s;
  s.cpus = {here};
  const auto ok = svc::apply_realtime(s);
  EXPECT_EQ(ok.applied.cpus, std::vector<int>{here});
  EXPECT_TRUE(ok.warnings.empty());
  s.cpus = {CPU_SETSIZE - 1};
  const auto refused = svc::apply_realtime(s);
  EXPECT_TRUE(refused.applied.cpus.empty());
  ASSERT_EQ(refused.warnings.size(), 1u);
  EXPECT_NE(refused.warnings[0].find("cpus"), std::string::npos) << refused.warnings[0];
  ASSERT_EQ(::sched_setaffinity(0, sizeof before, &before), 0);
#if !defined(__SANITIZE_ADDRESS__)  // the sanitizer's allocator has no mallopt: it is refused there
  // Preallocated memory works within the process's limits (glibc's allocator).
  svc::RealtimeSettings mem;
  mem.prefault_mb = 4;
  EXPECT_EQ(svc::apply_realtime(mem).applied.prefault_mb, 4u);
#endif
}

}  // namespace
}  // namespace dcalnet
