// Namespace hosts for real (label `hosts`: root, serial): made and removed on every exit path,
// left-overs found and removed, frames between hosts cross the switch, and the wire faults drop
// exactly what their counters say.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "hosts/deployment.hpp"
#include "hosts/tool.hpp"
#include "hosts/wire_faults.hpp"
#include "netns_test_util.hpp"

namespace fs = std::filesystem;
using namespace dcalnet::hosts;
using namespace dcalnet::hosts::test;
using namespace std::chrono_literals;

namespace {

fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::path(::testing::TempDir()) /
                     ("dcalnet-netns-" + std::to_string(::getpid()) + "-" + info->name());
  fs::create_directories(d);
  return d;
}

HostsFile three_hosts(const fs::path& dir) {
  const fs::path f = dir / "three.yaml";
  std::ofstream(f) << "kind: netns\nnetwork: {subnet: 10.78.0.0/24}\nhosts:\n"
                      "  a: {services: [plant]}\n  b: {services: [controller, planner]}\n"
                      "  c: {services: [monitor, launcher]}\n";
  return load_hosts(f);
}

UpOptions options() {
  UpOptions o;
  o.bin_dir = DCALNET_BIN_DIR;
  return o;
}

bool all_gone(const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (ns_exists(n)) return false;
  return true;
}

class Netns : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "namespace hosts need root";
    dir_ = test_dir();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_F(Netns, UpMakesConnectedHostsAndDownRemovesEverything) {
  const HostsFile h = three_hosts(dir_);
  std::vector<std::string> names;
  {
    auto d = Deployment::up(h, options());
    ASSERT_FALSE(d->attached());
    names = d->plan().namespaces();
    ASSERT_EQ(names.size(), 4u);
    for (const auto& n : names) EXPECT_TRUE(ns_exists(n)) << n;
    // The owner is this process: its PID is in every name.
    EXPECT_EQ(d->state().owner, ::getpid());
    EXPECT_NE(names[0].find(std::to_string(::getpid())), std::string::npos);
    // Each host has its address on dcn0, and nothing but lo and dcn0.
    const std::string addr = check_tool({"ip", "-n", d->namespace_of("b"), "-o", "-4", "addr", "show"});
    EXPECT_NE(addr.find("dcn0"), std::string::npos) << addr;
    EXPECT_NE(addr.find("10.78.0.2/24"), std::string::npos) << addr;
    const std::string links = check_tool({"ip", "-n", d->namespace_of("b"), "-o", "link", "show"});
    EXPECT_EQ(std::count(links.begin(), links.end(), '\n'), 2) << links;
    // The transport profile is generated per host.
    std::ifstream tf(d->transport_file("a"));
    std::stringstream ts;
    ts << tf.rdbuf();
    const std::string t = ts.str();
    EXPECT_NE(t.find("interface_addresses: [10.78.0.1]"), std::string::npos) << t;
    // Frames go from host to host through the switch.
    NsUdp a(d->namespace_of("a"), 0), c(d->namespace_of("c"), 7411);
    for (int i = 0; i < 50; ++i) ASSERT_TRUE(a.send("10.78.0.3", 7411, std::to_string(i)));
    EXPECT_EQ(c.drain(200ms), 50);
    // A service's command line runs it inside its host.
    const auto cmd = d->command_for("planner", {"/bin/true"});
    ASSERT_GE(cmd.size(), 5u);
    EXPECT_EQ(cmd[1], "netns");
    EXPECT_EQ(cmd[3], d->namespace_of("b"));
    EXPECT_EQ(run_tool(cmd).code, 0);
    const auto problems = d->down();
    EXPECT_TRUE(problems.empty()) << problems.front();
    EXPECT_TRUE(all_gone(names));
    EXPECT_FALSE(fs::exists(state_file(::getpid())));
  }
}

TEST_F(Netns, AnExceptionUnwindingTheOwnerRemovesTheHosts) {
  const HostsFile h = three_hosts(dir_);
  std::vector<std::string> names;
  try {
    auto d = Deployment::up(h, options());
    names = d->plan().namespaces();
    throw std::runtime_error("a failing run");
  } catch (const std::runtime_error&) {
  }
  ASSERT_FALSE(names.empty());
  EXPECT_TRUE(all_gone(names));
}

// The owner is SIGKILLed (no destructor, no handler runs): its guardian sees the watch pipe close
// and removes every namespace.
TEST_F(Netns, ASigkilledOwnersHostsAreRemovedByItsGuardian) {
  const HostsFile h = three_hosts(dir_);
  int pipe_fd[2];
  ASSERT_EQ(::pipe(pipe_fd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fd[0]);
    try {
      auto d = Deployment::up(h, options());
      const std::string names = d->plan().switch_ns + "\n";
      [[maybe_unused]] auto w = ::write(pipe_fd[1], names.data(), names.size());
      for (;;) ::pause();
    } catch (...) {
      ::_exit(3);
    }
  }
  ::close(pipe_fd[1]);
  char buf[128] = {};
  const ssize_t got = ::read(pipe_fd[0], buf, sizeof buf - 1);
  ::close(pipe_fd[0]);
  ASSERT_GT(got, 0) << "the child could not bring the hosts up";
  std::string sw(buf);
  sw.pop_back();
  EXPECT_TRUE(ns_exists(sw));
  const NetnsPlan plan = make_plan(h, child);
  ::kill(child, SIGKILL);
  int st = 0;
  ::waitpid(child, &st, 0);
  // The guardian needs about 10 ip calls (~10 ms each here); 10 s is generous for a loaded machine.
  EXPECT_TRUE(eventually([&] { return all_gone(plan.namespaces()); }, 10s));
  EXPECT_TRUE(eventually([&] { return !fs::exists(state_file(child)); }, 2s));
}

// Owner and guardian both SIGKILLed: the left-over stays until the next up(), which removes it.
TEST_F(Netns, ALeftOverOfADeadOwnerAndGuardianIsRemovedAtTheNextUp) {
  const HostsFile h = three_hosts(dir_);
  int pipe_fd[2];
  ASSERT_EQ(::pipe(pipe_fd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fd[0]);
    try {
      auto d = Deployment::up(h, options());
      const std::string g = std::to_string(d->state().guardian) + "\n";
      [[maybe_unused]] auto w = ::write(pipe_fd[1], g.data(), g.size());
      for (;;) ::pause();
    } catch (...) {
      ::_exit(3);
    }
  }
  ::close(pipe_fd[1]);
  char buf[32] = {};
  ASSERT_GT(::read(pipe_fd[0], buf, sizeof buf - 1), 0);
  ::close(pipe_fd[0]);
  const pid_t guardian = static_cast<pid_t>(std::stol(buf));
  ::kill(guardian, SIGKILL);  // first: it must not get the chance to clean up
  ASSERT_TRUE(eventually([&] { return !process_start_time(guardian); }, 5s));
  ::kill(child, SIGKILL);
  int st = 0;
  ::waitpid(child, &st, 0);
  const NetnsPlan plan = make_plan(h, child);
  for (const auto& n : plan.namespaces()) EXPECT_TRUE(ns_exists(n)) << n << " should be left over";
  bool listed = false;
  for (const auto& l : find_leftovers()) listed = listed || l.owner == child;
  EXPECT_TRUE(listed);

  auto d = Deployment::up(h, options());
  bool reported = false;
  for (const auto& line : d->cleaned()) reported = reported || line.find(plan.switch_ns) != std::string::npos;
  EXPECT_TRUE(reported) << "the next up() reports the left-over it removed";
  EXPECT_TRUE(all_gone(plan.namespaces()));
  EXPECT_FALSE(fs::exists(state_file(child)));
  for (const auto& n : d->plan().namespaces()) EXPECT_TRUE(ns_exists(n)) << n;
}

TEST_F(Netns, StandaloneHostsOutliveALaunchThatAttachesToThem) {
  const HostsFile h = three_hosts(dir_);
  const std::string cli = std::string(DCALNET_BIN_DIR) + "/dcalnet";
  const auto up = run_tool({cli, "hosts", "up", h.source.string()});
  ASSERT_EQ(up.code, 0) << up.out << up.err;
  std::vector<std::string> names;
  {
    auto d = Deployment::up(h, options());
    EXPECT_TRUE(d->attached());
    names = d->plan().namespaces();
    EXPECT_NE(d->state().owner, ::getpid());
  }
  for (const auto& n : names) EXPECT_TRUE(ns_exists(n)) << n << ": an attached launch leaves them up";
  const auto again = run_tool({cli, "hosts", "up", h.source.string()});
  EXPECT_EQ(again.code, 1) << "already up";
  const auto down = run_tool({cli, "hosts", "down", h.source.string()});
  EXPECT_EQ(down.code, 0) << down.out << down.err;
  EXPECT_TRUE(all_gone(names));
  EXPECT_EQ(run_tool({cli, "hosts", "down", h.source.string()}).code, 1) << "nothing to take down";
}

// ---- wire faults ------------------------------------------------------------------------------

class Wire : public Netns {
 protected:
  void SetUp() override {
    Netns::SetUp();
    if (IsSkipped()) return;
    d_ = Deployment::up(three_hosts(dir_), options());
    wire_ = std::make_unique<WireFaults>(d_->plan());
    a_ = std::make_unique<NsUdp>(d_->namespace_of("a"), 7411);
    b_ = std::make_unique<NsUdp>(d_->namespace_of("b"), 7411);
    c_ = std::make_unique<NsUdp>(d_->namespace_of("c"), 7411);
  }
  void TearDown() override {
    a_.reset(), b_.reset(), c_.reset();
    wire_.reset();
    d_.reset();
    Netns::TearDown();
  }
  /// Sends n numbered frames, 100 at a time, collecting what arrives; returns the numbers.
  static std::set<int> exchange(NsUdp& from, NsUdp& to, const std::string& addr, int n) {
    std::set<int> got;
    for (int i = 0; i < n; ++i) {
      EXPECT_TRUE(from.send(addr, 7411, std::to_string(i)));
      if (i % 100 == 99 || i == n - 1) {
        std::string one;
        while (to.drain_one(30ms, &one)) got.insert(std::stoi(one));
      }
    }
    return got;
  }
  std::unique_ptr<Deployment> d_;
  std::unique_ptr<WireFaults> wire_;
  std::unique_ptr<NsUdp> a_, b_, c_;
};

TEST_F(Wire, RandomLossDropsWhatItsCountersSayAtTheConfiguredRate) {
  WireFault f;
  f.kind = WireFault::Kind::Loss;
  f.host = "a";
  f.rate = 0.2;
  const int id = wire_->add(f);
  constexpr int kN = 5000;
  const auto got = exchange(*a_, *b_, "10.78.0.2", kN);
  const WireCounters c = wire_->remove(id);
  // Identities: the fault saw every frame a sent, and what it dropped is exactly what b missed.
  EXPECT_EQ(c.seen, static_cast<std::uint64_t>(kN));
  EXPECT_EQ(c.dropped + got.size(), static_cast<std::uint64_t>(kN));
  // Rate: binomial(5000, 0.2) has σ = 28 frames; 5σ = 0.028 of the fraction.
  EXPECT_NEAR(c.fraction(), 0.2, 5.0 * std::sqrt(0.2 * 0.8 / kN)) << c.dropped << " of " << c.seen;
  // Removed: nothing is dropped any more, and the final counters stay readable.
  EXPECT_EQ(exchange(*a_, *b_, "10.78.0.2", 500).size(), 500u);
  EXPECT_EQ(wire_->counters(id).dropped, c.dropped);
  const auto ports = wire_->ports();
  EXPECT_EQ(ports.at("a").in_frames, static_cast<std::uint64_t>(kN + 500));
  EXPECT_EQ(ports.at("b").out_frames, got.size() + 500);
}

TEST_F(Wire, BurstLossDropsRunsOfExactlyBurstFrames) {
  WireFault f;
  f.kind = WireFault::Kind::Burst;
  f.host = "a";
  f.burst = 3;
  f.every = 10;
  const int id = wire_->add(f);
  const auto got = exchange(*a_, *b_, "10.78.0.2", 1000);
  const WireCounters c = wire_->remove(id);
  EXPECT_EQ(c.dropped, 300u);
  EXPECT_EQ(got.size(), 700u);
  // The gaps in the received numbers are runs of exactly 3.
  int run = 0, runs = 0;
  for (int i = 0; i < 1000; ++i) {
    if (!got.count(i)) {
      ++run;
      continue;
    }
    if (run) {
      EXPECT_EQ(run, 3) << "a run of " << run << " before frame " << i;
    }
    runs += run ? 1 : 0;
    run = 0;
  }
  EXPECT_EQ(runs + (run ? 1 : 0), 100);
}

TEST_F(Wire, OneWayLossActsOnOneDirectionAndOneLinkOnly) {
  WireFault f;
  f.kind = WireFault::Kind::Loss;
  f.host = "a";
  f.peer = "b";
  f.direction = WireFault::Direction::Out;
  f.rate = 1.0;
  const int id = wire_->add(f);
  EXPECT_EQ(exchange(*a_, *b_, "10.78.0.2", 200).size(), 0u) << "a → b: all lost";
  EXPECT_EQ(exchange(*b_, *a_, "10.78.0.1", 200).size(), 200u) << "b → a: the other direction";
  EXPECT_EQ(exchange(*a_, *c_, "10.78.0.3", 200).size(), 200u) << "a → c: another link";
  EXPECT_EQ(wire_->remove(id).dropped, 200u);
}

TEST_F(Wire, APartitionCutsAHostOffBothWaysUntilRemoved) {
  WireFault f;
  f.kind = WireFault::Kind::Partition;
  f.host = "a";
  const int id = wire_->add(f);
  EXPECT_EQ(exchange(*a_, *b_, "10.78.0.2", 100).size(), 0u);
  EXPECT_EQ(exchange(*c_, *a_, "10.78.0.1", 100).size(), 0u);
  EXPECT_EQ(exchange(*b_, *c_, "10.78.0.3", 100).size(), 100u) << "the others still talk";
  const WireCounters c = wire_->remove(id);
  EXPECT_EQ(c.seen, c.dropped);
  EXPECT_EQ(c.dropped, 200u);  // every IPv4 frame, and nothing else crosses (no ARP)
  EXPECT_EQ(exchange(*a_, *b_, "10.78.0.2", 100).size(), 100u) << "reconnected";
}

TEST_F(Wire, AFlowCountsItsFramesInAndOutOfTheSwitchBySizeAndPort) {
  wire_->add_flow({"big", "a", "b", 7400, 7420, 8 + 100, {}});  // UDP length >= 108: payloads of 100+
  wire_->add_flow({"all_ab", "a", "b", 0, 65535, 0, {}});
  // A port list (the user ports of a host's participants, 7411 + 2p) counts those ports only.
  wire_->add_flow({"listed", "a", "b", 0, 0, 0, {7411, 7413}});
  WireFault f;
  f.kind = WireFault::Kind::Burst;
  f.host = "a";
  f.burst = 1;
  f.every = 4;  // every 4th frame a sends is dropped
  const int id = wire_->add(f);
  // 100 small frames, then 100 big ones, to port 7411; 50 big ones to another port.
  NsUdp other(d_->namespace_of("b"), 9000);
  for (int i = 0; i < 100; ++i) a_->send("10.78.0.2", 7411, std::to_string(i));
  for (int i = 0; i < 100; ++i) a_->send("10.78.0.2", 7411, std::string(150, 'x'));
  for (int i = 0; i < 50; ++i) a_->send("10.78.0.2", 9000, std::string(150, 'y'));
  const int got = b_->drain(200ms) + other.drain(200ms);
  const auto fl = wire_->flows();
  wire_->remove(id);
  EXPECT_EQ(fl.at("big").sent, 100u);
  EXPECT_EQ(fl.at("big").dropped(), 25u) << "one frame in four";
  EXPECT_EQ(fl.at("all_ab").sent, 250u);
  EXPECT_EQ(fl.at("listed").sent, 200u) << "7411 only: the 50 frames to 9000 are not on the list";
  EXPECT_EQ(fl.at("all_ab").delivered, static_cast<std::uint64_t>(got));
  EXPECT_THROW(wire_->add_flow({"big", "a", "b", 0, 1, 0, {}}), HostsError) << "a name is counted once";
  EXPECT_THROW(wire_->add_flow({"x", "a", "nowhere", 0, 1, 0, {}}), HostsError);
}

TEST_F(Wire, BadFaultsAreRefusedNamingTheField) {
  WireFault f;
  f.host = "nowhere";
  f.rate = 0.1;
  try {
    wire_->add(f);
    ADD_FAILURE();
  } catch (const HostsError& e) {
    EXPECT_NE(std::string(e.what()).find("host = 'nowhere'"), std::string::npos) << e.what();
  }
  f.host = "a";
  f.rate = 1.5;
  EXPECT_THROW(wire_->add(f), HostsError);
  f.kind = WireFault::Kind::Burst;
  f.burst = 5;
  f.every = 5;
  EXPECT_THROW(wire_->add(f), HostsError);
  f.kind = WireFault::Kind::Loss;
  f.rate = 0.1;
  f.peer = "a";
  EXPECT_THROW(wire_->add(f), HostsError);
  EXPECT_THROW(wire_->remove(99), HostsError);
}
