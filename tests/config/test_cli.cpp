// The command line never does the wrong thing quietly: help, unknown subcommands, --version,
// --log-level, argument errors, the exit-code table in every --help, the environment checked up
// front, and `dcalnet check` (exit 0 for valid files, 2 with the one error format otherwise).
// Runs the built binaries (nothing here opens a DDS participant).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/exit_codes.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kSource = DCALNET_SOURCE_DIR;

struct Result {
  int code = -1;
  std::string out;  // stdout and stderr together
};

/// Runs `cmd` through the shell; its exit code and output.
Result run(const std::string& cmd) {
  Result r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

const std::string kCli = std::string("env -u DCALNET_DDS -u DCALNET_CONTROL_DOMAIN -u DCALNET_TELEMETRY_DOMAIN ") +
                         DCALNET_CLI;

bool has(const Result& r, const std::string& s) { return r.out.find(s) != std::string::npos; }

TEST(Cli, HelpListsTheSubcommandsAndEndsWithTheExitCodes) {
  for (const std::string args : {" help", " --help"}) {
    const Result r = run(kCli + args);
    EXPECT_EQ(r.code, 0) << r.out;
    for (const char* sub : {"sim", "reproduce", "check", "help"}) EXPECT_TRUE(has(r, sub)) << sub << "\n" << r.out;
    EXPECT_TRUE(has(r, dcalnet::kExitCodeHelp)) << r.out;
    EXPECT_TRUE(has(r, "DCALNET_DDS")) << "the environment is documented:\n" << r.out;
  }
  // Every subcommand's help ends with the table, whoever wrote the subcommand.
  for (const char* sub : {"sim", "reproduce", "check"}) {
    const Result a = run(kCli + " help " + sub), b = run(kCli + " " + sub + " --help");
    EXPECT_EQ(a.code, 0) << a.out;
    EXPECT_EQ(b.code, 0) << b.out;
    EXPECT_EQ(a.out, b.out) << "`help SUB` is `SUB --help`";
    EXPECT_TRUE(has(a, dcalnet::kExitCodeHelp)) << sub << "\n" << a.out;
  }
}

TEST(Cli, UnknownOrMissingSubcommandSaysSoAndExits2) {
  const Result r = run(kCli + " simulate");
  EXPECT_EQ(r.code, dcalnet::kExitBadInput) << r.out;
  EXPECT_TRUE(has(r, "unknown subcommand 'simulate'")) << r.out;
  EXPECT_TRUE(has(r, "sim, reproduce")) << "lists the subcommands:\n" << r.out;
  EXPECT_FALSE(has(r, "A subcommand is required")) << r.out;
  const Result h = run(kCli + " help simulate");
  EXPECT_EQ(h.code, dcalnet::kExitBadInput) << h.out;
  EXPECT_TRUE(has(h, "unknown subcommand 'simulate'")) << h.out;
  const Result none = run(kCli);
  EXPECT_EQ(none.code, dcalnet::kExitBadInput) << none.out;
  EXPECT_TRUE(has(none, "no subcommand given")) << none.out;
}

TEST(Cli, VersionNamesTheProjectVersion) {
  const Result r = run(kCli + " --version");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("dcalnet " DCALNET_VERSION " (", 0), 0u) << r.out;
}

TEST(Cli, BadLogLevelIsBadInputNamingTheValue) {
  const Result r = run(kCli + " --log-level bogus check --reference");
  EXPECT_EQ(r.code, dcalnet::kExitBadInput) << r.out;
  EXPECT_TRUE(has(r, "bogus")) << r.out;
}

TEST(Cli, ArgumentErrorsExit2NotCli11Codes) {
  // A missing required option, an unknown option, a value that fails its check: all bad input.
  for (const std::string args : {" sim", " sim --scenario x.yaml --no-such-flag", " reproduce --out x --jobs 0",
                                 " check --kind bogus x.yaml"}) {
    const Result r = run(kCli + args);
    EXPECT_EQ(r.code, dcalnet::kExitBadInput) << args << "\n" << r.out;
  }
}

TEST(Cli, BadEnvironmentStopsBeforeAnythingRuns) {
  const Result r = run("DCALNET_DDS=fast-dds " + std::string(DCALNET_CLI) + " check " +
                       (kSource / "deploy/scenarios/case1.yaml").string());
  EXPECT_EQ(r.code, dcalnet::kExitBadInput) << r.out;
  EXPECT_TRUE(has(r, "environment: DCALNET_DDS = 'fast-dds': must be one of cyclone | fastdds")) << r.out;
  const Result d = run("DCALNET_CONTROL_DOMAIN=500 " + std::string(DCALNET_CLI) + " check --reference");
  EXPECT_EQ(d.code, dcalnet::kExitBadInput) << d.out;
  EXPECT_TRUE(has(d, "DCALNET_CONTROL_DOMAIN = '500'")) << d.out;
}

TEST(Cli, CheckValidatesWithoutRunning) {
  const fs::path d = kSource / "deploy";
  const Result ok = run(kCli + " check " + (d / "scenarios/case2.yaml").string() + " " +
                        (d / "links/burst_loss.yaml").string() + " " + (d / "experiments/case2-dcal.yaml").string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(has(ok, "case2.yaml: ok (scenario)")) << ok.out;
  EXPECT_TRUE(has(ok, "burst_loss.yaml: ok (links)")) << ok.out;
  EXPECT_TRUE(has(ok, "case2-dcal.yaml: ok (experiment)")) << ok.out;

  const fs::path bad = fs::path(::testing::TempDir()) / "dcalnet-check-bad.yaml";
  std::ofstream(bad) << "arm:\n  m1: 1e308\n";
  const Result b = run(kCli + " check " + bad.string() + " " + (d / "scenarios/case1.yaml").string());
  EXPECT_EQ(b.code, dcalnet::kExitBadInput) << b.out;
  EXPECT_TRUE(has(b, bad.string() + ":2: arm.m1 = '1e308': must be in (0, 1000] kg")) << b.out;
  EXPECT_TRUE(has(b, "case1.yaml: ok (scenario)")) << "every file is checked:\n" << b.out;
  const Result u = run(kCli + " check " + (fs::path(::testing::TempDir()) / "nope.yaml").string());
  EXPECT_EQ(u.code, dcalnet::kExitBadInput) << u.out;
  EXPECT_TRUE(has(u, "nope.yaml: no such file")) << u.out;
  fs::remove(bad);
}

#ifdef DCALNET_SERVICE
TEST(Cli, ServicesShareTheContract) {
  const std::string svc = DCALNET_SERVICE;
  const Result h = run(svc + " --help");
  EXPECT_EQ(h.code, 0) << h.out;
  EXPECT_TRUE(has(h, dcalnet::kExitCodeHelp)) << h.out;
  const Result l = run(svc + " --experiment x.yaml --log-level bogus");
  EXPECT_EQ(l.code, dcalnet::kExitBadInput) << l.out;
  EXPECT_TRUE(has(l, "bogus")) << l.out;
  const Result a = run(svc + " --no-such-flag");
  EXPECT_EQ(a.code, dcalnet::kExitBadInput) << a.out;
}
#endif

}  // namespace
