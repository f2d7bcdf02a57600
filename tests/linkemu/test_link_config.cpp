// YAML loading of deploy/links/*.yaml: presets load, bad input names file, line, link.key and value.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "linkemu/link_config.hpp"

namespace dcalnet::linkemu {
namespace {

namespace fs = std::filesystem;

const fs::path kLinks = fs::path(DCALNET_SOURCE_DIR) / "deploy" / "links";

fs::path write_temp(const std::string& name, const std::string& text) {
  const auto p = fs::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p;
}

/// Loads `text` from a temp file and returns the error it must raise.
LinkConfigError error_of(const std::string& name, const std::string& text) {
  const auto p = write_temp(name, text);
  try {
    load_links_file(p);
  } catch (const LinkConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return LinkConfigError("no error");
}

TEST(LinkConfig, NonePresetIsUnimpaired) {
  const auto links = load_links_file(kLinks / "none.yaml");
  ASSERT_EQ(links.count("state"), 1U);
  ASSERT_EQ(links.count("command"), 1U);
  for (const auto& [name, c] : links) {
    EXPECT_EQ(c.name, name);
    EXPECT_FALSE(c.impaired()) << name;
  }
}

TEST(LinkConfig, StudyPresetsLoadWithTheirImpairments) {
  const auto d = load_link(kLinks / "delay_2ms_jitter_1ms.yaml", "state");
  EXPECT_DOUBLE_EQ(d.delay_s, 2e-3);
  EXPECT_EQ(d.jitter.distribution, JitterConfig::Distribution::Uniform);
  EXPECT_DOUBLE_EQ(d.jitter.width_s, 1e-3);

  const auto b = load_link(kLinks / "loss_5pct.yaml", "command");
  EXPECT_EQ(b.loss.model, LossConfig::Model::Bernoulli);
  EXPECT_DOUBLE_EQ(b.loss.p, 0.05);

  const auto g = load_link(kLinks / "burst_loss.yaml", "state");
  EXPECT_EQ(g.loss.model, LossConfig::Model::GilbertElliott);
  EXPECT_GT(g.loss.stationary_loss(), 0.0);

  // Every preset in the folder must load (a broken file would otherwise surface only in a run).
  for (const auto& f : fs::directory_iterator(kLinks)) {
    if (f.path().extension() == ".yaml") {
      EXPECT_NO_THROW(load_links_file(f.path())) << f.path();
    }
  }
}

TEST(LinkConfig, FullSyntaxParses) {
  const auto links = parse_links(R"(
state:
  delay_s: 0.003
  jitter: {distribution: normal, width_s: 0.0005}
  loss: {model: gilbert_elliott, p_gb: 0.02, p_bg: 0.3, loss_good: 0.001, loss_bad: 0.6}
  duplicate_p: 0.01
  reorder: {p: 0.02, extra_delay_s: 0.004}
command:
)", "inline");
  const auto& s = links.at("state");
  EXPECT_DOUBLE_EQ(s.delay_s, 0.003);
  EXPECT_EQ(s.jitter.distribution, JitterConfig::Distribution::Normal);
  EXPECT_DOUBLE_EQ(s.loss.p_gb, 0.02);
  EXPECT_DOUBLE_EQ(s.loss.loss_bad, 0.6);
  EXPECT_DOUBLE_EQ(s.duplicate_p, 0.01);
  EXPECT_DOUBLE_EQ(s.reorder.extra_delay_s, 0.004);
  EXPECT_FALSE(links.at("command").impaired());  // "command:" alone = pass-through
}

TEST(LinkConfig, UnknownKeyNamesFileLinkAndKey) {
  const auto e = error_of("unknown.yaml", "state:\n  delay_s: 0.001\n  jiter: {distribution: none}\n");
  EXPECT_EQ(e.key(), "state.jiter");  // the link's name leads the dotted key
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find(":3: state.jiter = '{distribution: none}': unknown key"), std::string::npos)
      << e.what();
}

TEST(LinkConfig, KeyOfAnotherLossModelIsUnknown) {
  const auto e = error_of("model_key.yaml", "command:\n  loss: {model: bernoulli, p: 0.1, p_gb: 0.2}\n");
  EXPECT_EQ(e.key(), "command.loss.p_gb");
  EXPECT_NE(std::string(e.what()).find("only allowed with command.loss.model: gilbert_elliott"), std::string::npos)
      << e.what();
}

TEST(LinkConfig, ProbabilityOutOfRangeNamesValue) {
  const auto e = error_of("prob.yaml", "state:\n  loss: {model: bernoulli, p: 1.5}\n");
  EXPECT_EQ(e.key(), "state.loss.p");
  EXPECT_EQ(e.value(), "1.5");
  EXPECT_NE(std::string(e.what()).find("[0, 1]"), std::string::npos) << e.what();
}

TEST(LinkConfig, NegativeDelayAndNonNumbersAreRejected) {
  EXPECT_EQ(error_of("neg.yaml", "state:\n  delay_s: -0.001\n").key(), "state.delay_s");
  const auto e = error_of("nan.yaml", "state:\n  jitter: {distribution: uniform, width_s: abc}\n");
  EXPECT_EQ(e.key(), "state.jitter.width_s");
  EXPECT_EQ(e.value(), "abc");
  EXPECT_EQ(error_of("dist.yaml", "state:\n  jitter: {distribution: gauss, width_s: 0.1}\n").key(),
            "state.jitter.distribution");
  EXPECT_EQ(error_of("ge.yaml", "state:\n  loss: {model: gilbert_elliott, p_gb: 0.1}\n").key(),
            "state.loss.p_bg");  // missing
  EXPECT_EQ(error_of("reo.yaml", "state:\n  reorder: {p: 0.1}\n").key(), "state.reorder.extra_delay_s");
  EXPECT_EQ(error_of("dup.yaml", "state:\n  duplicate_p: -0.1\n").key(), "state.duplicate_p");
  EXPECT_EQ(error_of("far.yaml", "state:\n  delay_s: 60\n").key(), "state.delay_s");  // 10 s at most
}

TEST(LinkConfig, MissingLinkAndMissingFileAreNamed) {
  try {
    load_link(kLinks / "none.yaml", "telemetry");
    FAIL();
  } catch (const LinkConfigError& e) {
    EXPECT_EQ(e.key(), "telemetry");
    EXPECT_NE(std::string(e.what()).find("none.yaml"), std::string::npos);
  }
  EXPECT_THROW(load_links_file(kLinks / "does_not_exist.yaml"), LinkConfigError);
  EXPECT_THROW(parse_links("state: [1, 2", "broken"), LinkConfigError);
  EXPECT_THROW(parse_links("", "empty"), LinkConfigError);
  EXPECT_THROW(parse_links("{}", "no links"), LinkConfigError);
}

TEST(LinkConfig, ValidateCatchesConfigsBuiltInCode) {
  LinkConfig c;
  c.name = "x";
  c.reorder.p = 2.0;
  try {
    validate(c);
    FAIL();
  } catch (const LinkConfigError& e) {
    EXPECT_EQ(e.key(), "x.reorder.p");
    EXPECT_EQ(e.value(), "2");
  }
}

TEST(LinkConfig, GilbertElliottStationaryFormulas) {
  LossConfig l;
  l.model = LossConfig::Model::GilbertElliott;
  l.p_gb = 0.01;
  l.p_bg = 0.24;
  l.loss_good = 0.0;
  l.loss_bad = 0.5;
  EXPECT_DOUBLE_EQ(l.stationary_bad(), 0.04);          // 0.01 / 0.25
  EXPECT_DOUBLE_EQ(l.stationary_loss(), 0.04 * 0.5);  // π_B · loss_bad
}

}  // namespace
}  // namespace dcalnet::linkemu
