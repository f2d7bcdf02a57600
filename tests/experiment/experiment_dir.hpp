#pragma once
// A private folder laid out like deploy/ (scenarios/, qos/, dds/, links/, experiments/) for tests
// of experiment files: experiment(extra) writes the minimal valid experiment plus `extra`
// top-level YAML; the folder is per test (pid + test name) and removed after it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace dcalnet::test {

inline void write(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

class ExperimentDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("dcalnet-exp-" + std::to_string(::getpid()) + "-" + info->name());
    std::filesystem::remove_all(dir_);
    write(dir_ / "scenarios/short.yaml",
          "name: short\ntiming: {duration: 0.5}\ndisturbances: {d_q: {amplitude: 5.0, "
          "frequency_hz: 2.0}}\nseed: 7\n");
    write(dir_ / "qos/dcalnet.yaml", "# contents are the DDS adapter's business\n");
    write(dir_ / "dds/loopback.yaml", "# idem\n");
    write(dir_ / "links/lossy.yaml", "state:\n  loss: {model: bernoulli, p: 0.05}\ncommand:\n  delay_s: 0.002\n");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// The minimal valid experiment, plus `extra` top-level YAML.
  std::filesystem::path experiment(const std::string& extra, const std::string& name = "exp.yaml") {
    const std::filesystem::path p = dir_ / "experiments" / name;
    write(p, "scenario: ../scenarios/short.yaml\ndds: {qos: ../qos/dcalnet.yaml, transport: "
             "../dds/loopback.yaml}\n" + extra);
    return p;
  }

  std::filesystem::path dir_;
};

}  // namespace dcalnet::test
