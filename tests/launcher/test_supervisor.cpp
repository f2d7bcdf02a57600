// The launcher's process supervision with dummy children (/bin/sh, /bin/sleep): exit statuses,
// logs, the restart policy, the ordered stop, process groups and the parent-death signal.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "launcher/process.hpp"
#include "launcher/shm.hpp"
#include "launcher/supervisor.hpp"

namespace fs = std::filesystem;
using namespace dcalnet::launcher;
using namespace std::chrono_literals;

namespace {

class Supervision : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("dcalnet-sup-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  SpawnSpec sh(const std::string& name, const std::string& script) {
    return SpawnSpec{name, {"/bin/sh", "-c", script}, dir_ / (name + ".log"), {}};
  }
  std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  /// Waits (bounded) until a file holds a pid.
  pid_t read_pid(const fs::path& p) {
    for (int i = 0; i < 500; ++i) {
      std::ifstream in(p);
      pid_t pid = 0;
      if (in >> pid && pid > 0) return pid;
      std::this_thread::sleep_for(10ms);
    }
    return -1;
  }
  /// Bounded wait for a pid to disappear (the kernel delivers PDEATHSIG asynchronously).
  static bool gone_within(pid_t pid, std::chrono::milliseconds t) {
    const auto end = std::chrono::steady_clock::now() + t;
    while (process_alive(pid))
      if (std::chrono::steady_clock::now() > end) return false;
      else std::this_thread::sleep_for(5ms);
    return true;
  }

  fs::path dir_;
};

TEST_F(Supervision, ExitCodeAndLogAreCaptured) {
  Child c(sh("hello", "echo out; echo err >&2; exit 3"));
  const auto st = c.wait_for(10s);
  ASSERT_TRUE(st);
  EXPECT_FALSE(st->ok());
  EXPECT_EQ(st->code, 3);
  EXPECT_EQ(st->text(), "exit 3");
  const std::string log = slurp(dir_ / "hello.log");
  EXPECT_NE(log.find("out"), std::string::npos);
  EXPECT_NE(log.find("err"), std::string::npos);
}

TEST_F(Supervision, SignalDeathIsReported) {
  Child c(SpawnSpec{"sleeper", {"sleep", "60"}, {}, {}});
  c.signal_group(SIGKILL);
  const auto st = c.wait_for(10s);
  ASSERT_TRUE(st);
  EXPECT_TRUE(st->signaled);
  EXPECT_EQ(st->signal, SIGKILL);
}

TEST_F(Supervision, MissingProgramIsAnErrorNotExit127) {
  EXPECT_THROW(Child(SpawnSpec{"x", {"/nonexistent/dcalnet-nothing"}, {}, {}}), ProcessError);
  EXPECT_THROW(Child(SpawnSpec{"x", {"dcalnet-no-such-program-in-path"}, {}, {}}), ProcessError);
  // Exists but cannot be executed: exec fails in the child and the errno comes back.
  const fs::path noexec = dir_ / "noexec.sh";
  std::ofstream(noexec) << "#!/bin/sh\n";
  fs::permissions(noexec, fs::perms::owner_all);
  std::ofstream(noexec, std::ios::trunc) << "not an executable format";
  EXPECT_THROW(Child(SpawnSpec{"x", {noexec.string()}, {}, {}}), ProcessError);
}

TEST_F(Supervision, EnvironmentOverridesAreSeen) {
  Child c(SpawnSpec{"env", {"/bin/sh", "-c", "echo \"v=$DCALNET_TEST_VAR\""}, dir_ / "env.log",
                    {"DCALNET_TEST_VAR=42"}});
  ASSERT_TRUE(c.wait_for(10s));
  EXPECT_NE(slurp(dir_ / "env.log").find("v=42"), std::string::npos);
}

TEST_F(Supervision, ChildLeadsItsOwnProcessGroup) {
  Child c(SpawnSpec{"sleeper", {"sleep", "60"}, {}, {}});
  EXPECT_EQ(::getpgid(c.pid()), c.pid());
  EXPECT_NE(::getpgid(c.pid()), ::getpgrp()) << "a terminal's Ctrl-C must reach only the launcher";
}

TEST_F(Supervision, DestructorLeavesNoProcess) {
  pid_t pid = -1;
  {
    Child c(SpawnSpec{"sleeper", {"sleep", "60"}, {}, {}});
    pid = c.pid();
    ASSERT_TRUE(process_alive(pid));
  }
  EXPECT_FALSE(process_alive(pid));
}

TEST_F(Supervision, RestartPolicyStopsAfterMaxRestarts) {
  Supervisor s;
  s.start({sh("flaky", "exit 1"), true, 2});
  std::vector<SupervisionEvent> all;
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < end) {
    for (auto& e : s.poll()) all.push_back(e);
    if (!all.empty() && all.back().kind == SupervisionEvent::Kind::GaveUp) break;
    std::this_thread::sleep_for(5ms);
  }
  const auto& rec = s.records().at(0);
  EXPECT_EQ(rec.restarts(), 2);
  EXPECT_EQ(rec.runs.size(), 3u);
  EXPECT_TRUE(rec.failed());
  int restarted = 0;
  for (const auto& e : all) restarted += e.kind == SupervisionEvent::Kind::Restarted;
  EXPECT_EQ(restarted, 2);
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.back().kind, SupervisionEvent::Kind::GaveUp);
  EXPECT_NE(slurp(dir_ / "flaky.log").find("restart 2 of 2"), std::string::npos);
}

TEST_F(Supervision, RestartThatRecoversIsNotAFailure) {
  const fs::path marker = dir_ / "crashed-once";
  Supervisor s;
  // Fails on the first life only (like a controller that crashes once and comes back).
  s.start({sh("phoenix", "if [ -e " + marker.string() + " ]; then exit 0; else touch " +
                             marker.string() + "; kill -9 $$; fi"),
           true, 3});
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (!s.all_exited() && std::chrono::steady_clock::now() < end) {
    s.poll();
    std::this_thread::sleep_for(5ms);
  }
  s.poll();
  const auto& rec = s.records().at(0);
  ASSERT_EQ(rec.runs.size(), 2u);
  EXPECT_TRUE(rec.runs[0].status->signaled);
  EXPECT_TRUE(rec.runs[1].status->ok());
  EXPECT_EQ(rec.restarts(), 1);
  EXPECT_FALSE(rec.failed());
}

TEST_F(Supervision, NoRestartWithoutThePolicyOrAfterACleanExit) {
  Supervisor s;
  s.start({sh("once", "exit 2"), false, 3});
  s.start({sh("clean", "exit 0"), true, 3});
  ASSERT_TRUE(s.wait_all(10s));
  s.poll();
  EXPECT_EQ(s.records().at(0).restarts(), 0);
  EXPECT_TRUE(s.records().at(0).failed());
  EXPECT_EQ(s.records().at(1).restarts(), 0);
  EXPECT_FALSE(s.records().at(1).failed());
}

TEST_F(Supervision, StopAllTermsThenKillsTheWholeGroup) {
  const fs::path gpid = dir_ / "grandchild.pid";
  Supervisor s;
  s.start({SpawnSpec{"polite", {"sleep", "60"}, {}, {}}, true, 3});
  // Ignores SIGTERM and has a child of its own that ignores it too: only SIGKILL of the group helps.
  s.start({sh("stubborn", "trap '' TERM; sleep 60 & echo $! > " + gpid.string() + "; wait"), true, 3});
  const pid_t grandchild = read_pid(gpid);
  ASSERT_GT(grandchild, 0);
  const pid_t polite = s.pid("polite"), stubborn = s.pid("stubborn");
  const auto killed = s.stop_all(500ms);
  EXPECT_EQ(killed, std::vector<std::string>{"stubborn"});
  EXPECT_FALSE(process_alive(polite));
  EXPECT_FALSE(process_alive(stubborn));
  EXPECT_TRUE(gone_within(grandchild, 5s)) << "the group's other members die with it";
  const auto& rec = s.records();
  EXPECT_TRUE(rec[0].runs.back().stopped_by_launcher);
  EXPECT_FALSE(rec[0].failed()) << "a stop we asked for is not a failure";
  EXPECT_EQ(rec[0].restarts(), 0) << "no restarts while stopping";
  EXPECT_TRUE(rec[1].runs.back().killed_by_launcher);
  EXPECT_TRUE(rec[1].failed()) << "ignoring SIGTERM breaks the 2 s stop contract";
}

TEST_F(Supervision, ChildrenDieWithASigkilledLauncher) {
  // A stand-in launcher (forked from this test) spawns a Child and is then SIGKILLed: no
  // destructor runs, only PR_SET_PDEATHSIG can take the child down.
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t launcher = ::fork();
  ASSERT_GE(launcher, 0);
  if (launcher == 0) {
    ::close(fds[0]);
    try {
      Child c(SpawnSpec{"orphan-to-be", {"sleep", "60"}, {}, {}});
      const pid_t p = c.pid();
      [[maybe_unused]] auto w = ::write(fds[1], &p, sizeof p);
      ::pause();
    } catch (...) {
    }
    ::_exit(1);
  }
  ::close(fds[1]);
  pid_t child = -1;
  ASSERT_EQ(::read(fds[0], &child, sizeof child), static_cast<ssize_t>(sizeof child));
  ::close(fds[0]);
  ASSERT_TRUE(process_alive(child));
  ::kill(launcher, SIGKILL);
  int st = 0;
  ::waitpid(launcher, &st, 0);
  // 5 s: the kernel sends the signal at the parent's exit; this only bounds a loaded machine.
  EXPECT_TRUE(gone_within(child, 5s)) << "child " << child << " outlived its launcher";
  if (process_alive(child)) ::kill(child, SIGKILL);
}

TEST_F(Supervision, ShmCleanupRemovesOnlyNewUnusedFastDdsEntries) {
  const fs::path shm = dir_ / "shm";
  fs::create_directories(shm);
  std::ofstream(shm / "fastrtps_old");  // before the run: someone else's
  const auto before = fastdds_shm_entries(shm);
  std::ofstream(shm / "fast_datasharing_01.0f_x");  // left by a crashed child
  std::ofstream(shm / "sem.fastrtps_port7000_mutex");
  std::ofstream(shm / "not_fastdds");
  std::ofstream(shm / "fastrtps_busy");
  const int busy = ::open((shm / "fastrtps_busy").c_str(), O_RDONLY);  // a live process uses it
  ASSERT_GE(busy, 0);
  auto removed = clean_fastdds_shm(before, shm);
  ::close(busy);
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed,
            (std::vector<std::string>{"fast_datasharing_01.0f_x", "sem.fastrtps_port7000_mutex"}));
  EXPECT_TRUE(fs::exists(shm / "fastrtps_old"));
  EXPECT_TRUE(fs::exists(shm / "fastrtps_busy"));
  EXPECT_TRUE(fs::exists(shm / "not_fastdds"));
}

}  // namespace
