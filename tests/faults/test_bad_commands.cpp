// Bad commands at the plant (label `unit`): only commands a correct controller could have sent are
// applied; a forged one is rejected, counted, and never locks the genuine controller out.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "loop/plant_core.hpp"

using namespace dcalnet;
using namespace dcalnet::loop;

namespace {

dds::TorqueCommandMsg cmd(std::uint64_t seq, std::uint64_t state_seq, double t0, double t1) {
  dds::TorqueCommandMsg c;
  c.seq = seq;
  c.state_seq = state_seq;
  c.tau.resize(2);
  c.tau << t0, t1;
  return c;
}

class BadCommands : public ::testing::Test {
 protected:
  BadCommands() : a_(experiment::PlantPolicy{}, 2) { qd_.setZero(2); }
  /// The genuine controller: answers state k with seq k + 1, τ = (k, -k); applied at step k.
  void genuine(std::uint64_t k) {
    ASSERT_EQ(a_.offer(cmd(k + 1, k, double(k), -double(k)), k, k), CommandArbiter::Offer::Accepted) << k;
    const AppliedTorque& t = a_.select(k, qd_);
    ASSERT_EQ(t.kind, AppliedKind::Command) << k;
    ASSERT_EQ(t.state_seq, k);
    ASSERT_DOUBLE_EQ(t.tau[0], double(k));
  }
  CommandArbiter a_;
  Vec qd_;
};

TEST_F(BadCommands, AnAnswerToAStateNeverPublishedIsRejectedAndLocksNobodyOut) {
  for (std::uint64_t k = 0; k < 100; ++k) genuine(k);
  // At step 100 (state 100 is the newest published), someone answers state 1e9.
  EXPECT_EQ(a_.offer(cmd(101, 1'000'000'000, 1e3, 1e3), 100, 100), CommandArbiter::Offer::Future);
  EXPECT_EQ(a_.offer(cmd(102, 101, 1e3, 1e3), 100, 100), CommandArbiter::Offer::Future) << "even one ahead";
  // An empty answer to a future state is future too (not "a lost state").
  dds::TorqueCommandMsg empty = cmd(103, 5000, 0, 0);
  empty.tau.resize(0);
  EXPECT_EQ(a_.offer(empty, 100, 100), CommandArbiter::Offer::Future);
  EXPECT_EQ(a_.counters().rejected_future, 3u);
  EXPECT_EQ(a_.counters().empty, 0u);
  // The genuine controller goes on as if nothing happened.
  for (std::uint64_t k = 100; k < 200; ++k) genuine(k);
  EXPECT_EQ(a_.counters().rejected_older, 0u);
  EXPECT_EQ(a_.counters().steps_command, 200u);
  EXPECT_EQ(a_.counters().rejected(), 3u);
}

TEST_F(BadCommands, ASeqFarAheadOfTheStreamIsRejected) {
  for (std::uint64_t k = 0; k < 50; ++k) genuine(k);
  // Same state as the genuine answer that is about to come, seq 1e12: it would win the tie.
  EXPECT_EQ(a_.offer(cmd(1'000'000'000'000, 50, 1e3, 1e3), 50, 50), CommandArbiter::Offer::SeqJump);
  EXPECT_EQ(a_.counters().rejected_seq_jump, 1u);
  for (std::uint64_t k = 50; k < 100; ++k) genuine(k);
  EXPECT_EQ(a_.counters().rejected_older, 0u);
}

TEST_F(BadCommands, AGenuineControllerAfterAnOutageOrARestartIsAccepted) {
  for (std::uint64_t k = 0; k < 50; ++k) genuine(k);
  // 1 s (1000 periods) without a command reaching the plant while the controller sent holds:
  // its seq ran ~1000 ahead, within 2·1000 + kSeqSlack.
  for (std::uint64_t k = 50; k < 1050; ++k) a_.select(k, qd_);
  EXPECT_EQ(a_.offer(cmd(51 + 1000, 1050, 1, 1), 1050, 1050), CommandArbiter::Offer::Accepted);
  EXPECT_EQ(a_.select(1050, qd_).kind, AppliedKind::Command);
  // A restarted controller counts its seq from 1 again: the newer state wins.
  EXPECT_EQ(a_.offer(cmd(1, 1051, 2, 2), 1051, 1051), CommandArbiter::Offer::Accepted);
  EXPECT_EQ(a_.select(1051, qd_).kind, AppliedKind::Command);
  EXPECT_EQ(a_.counters().rejected(), 0u);
}

TEST_F(BadCommands, NonFiniteTorqueNeverReachesTheArmNorAStatistic) {
  for (std::uint64_t k = 0; k < 10; ++k) genuine(k);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(a_.offer(cmd(11, 10, nan, 0), 10, 10), CommandArbiter::Offer::NonFinite);
  EXPECT_EQ(a_.offer(cmd(11, 10, 0, -inf), 10, 10), CommandArbiter::Offer::NonFinite);
  const AppliedTorque& t = a_.select(10, qd_);
  EXPECT_EQ(t.kind, AppliedKind::Hold);
  EXPECT_TRUE(t.tau.allFinite());
  EXPECT_DOUBLE_EQ(t.tau[0], 9.0) << "the last valid command is held";
  dds::TorqueCommandMsg three = cmd(12, 11, 0, 0);
  three.tau.resize(3);
  three.tau.setZero();
  EXPECT_EQ(a_.offer(three, 11, 11), CommandArbiter::Offer::BadSize);
  EXPECT_EQ(a_.counters().rejected_nonfinite, 2u);
  EXPECT_EQ(a_.counters().rejected_size, 1u);
  genuine(11);
}

}  // namespace
