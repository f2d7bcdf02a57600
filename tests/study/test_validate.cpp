// A study's `validate:` points (label `system`): `dcalnet study` computes the point in process, re-runs
// it through `dcalnet launch` (lockstep on Cyclone: bit for bit the in-process point; realtime on both
// vendors) and writes each run's status and result into study.json and report.md; `--no-validate`
// skips them and says so (console, study.json, report.md) while the grid comes from the cache.
#include <gtest/gtest.h>

#include <cstdlib>

#include "system_util.hpp"

namespace dcalnet::systest {
namespace {

int run_study(const std::string& args, const fs::path& log) {
  const std::string cmd = (bin_dir() / "dcalnet").string() + " study " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(StudyValidate, ReRunsThePointOverDdsAndNoValidateSkipsIt) {
  const fs::path dir = fresh_dir("study-validate");
  const KeepOnFailure keep(dir);
  // 0.5 s of case ii (a short horizon keeps three launches cheap; the payload and disturbances act
  // from t = 0) with 2 periods of delay and 5 % loss: the emulator drops tens of samples.
  const fs::path sweep = dir / "tiny.yaml";
  write_file(sweep, "cases:\n  - {scenario: " + (source_dir() / "deploy/scenarios/case2.yaml").string() +
                        ", duration: 0.5}\nlaws: [dcal]\nseeds: 1\ngrid: {delay_steps: [0, 2], loss: [0]}\n"
                        "validate:\n  - {case: case2, law: dcal, delay_steps: 2, loss: 0.05, seed: 3}\n");
  const fs::path out = dir / "out";
  ASSERT_EQ(run_study(sweep.string() + " --out " + out.string() + " -j 1 --no-figures", dir / "study.log"), 0)
      << read_file(dir / "study.log");
  const auto j = read_json(out / "study.json");
  ASSERT_TRUE(j.contains("validation")) << j.dump(1);
  const auto& val = j["validation"];
  EXPECT_EQ(val["status"], "re-run");
  ASSERT_EQ(val["points"].size(), 1u);
  const auto& p = val["points"][0];
  EXPECT_EQ(p["status"], "re-run");
  EXPECT_EQ(p["case"], "case2");
  EXPECT_EQ(p["delay_steps"], 2);
  EXPECT_EQ(p["loss"], 0.05);
  EXPECT_EQ(p["seed"], 3);
  EXPECT_EQ(p["in_process"]["status"], "computed");
  ASSERT_TRUE(p["in_process"]["result"].is_object());
  const bool bounded = p["in_process"]["result"]["bounded"].get<bool>();
  ASSERT_EQ(p["runs"].size(), 3u);
  for (const auto& r : p["runs"]) {
    SCOPED_TRACE(r.dump());
    EXPECT_EQ(r["status"], "re-run");
    EXPECT_TRUE(r["failure"].is_null());
    ASSERT_TRUE(r["result"].is_object());
    if (r["mode"] == "lockstep") {
      EXPECT_EQ(r["vendor"], "cyclone");
      EXPECT_EQ(r["identical_to_in_process"], true);
      // Identical records: the same verdict and the same numbers.
      EXPECT_EQ(r["result"]["bounded"], bounded);
      EXPECT_EQ(r["result"]["rms_e_last4s"], p["in_process"]["result"]["rms_e_last4s"]);
      EXPECT_EQ(r["exit_code"], bounded ? 0 : 3);
    } else {
      EXPECT_TRUE(r["identical_to_in_process"].is_null());
      EXPECT_TRUE(r["vendor"] == "cyclone" || r["vendor"] == "fastdds");
    }
    EXPECT_TRUE(fs::exists(out / r["dir"].get<std::string>() / "timeseries.csv"));
  }
  const std::string report = read_file(out / "report.md");
  EXPECT_NE(report.find("| lockstep | cyclone | re-run | 0 | yes |"), std::string::npos) << report;

  // Again with --no-validate: nothing recomputed, the point listed as skipped everywhere.
  ASSERT_EQ(run_study(sweep.string() + " --out " + out.string() + " -j 1 --no-figures --no-validate", dir / "again.log"), 0)
      << read_file(dir / "again.log");
  const std::string log = read_file(dir / "again.log");
  EXPECT_NE(log.find("validate: 1 point skipped (--no-validate): case2/dcal d=2 j=0 loss=0.05 burst=1 seed=3"),
            std::string::npos) << log;
  EXPECT_EQ(log.find("dcalnet launch --mode"), std::string::npos) << log;
  const auto k = read_json(out / "study.json");
  EXPECT_EQ(k["counts"]["computed"], 0);
  EXPECT_EQ(k["validation"]["status"], "skipped");
  ASSERT_EQ(k["validation"]["points"].size(), 1u);
  EXPECT_EQ(k["validation"]["points"][0]["status"], "skipped");
  EXPECT_TRUE(k["validation"]["points"][0]["runs"].empty());
  EXPECT_NE(read_file(out / "report.md").find("Skipped (`--no-validate`)"), std::string::npos);
}

}  // namespace
}  // namespace dcalnet::systest
