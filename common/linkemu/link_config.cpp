#include "linkemu/link_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

namespace dcalnet::linkemu {

double LossConfig::stationary_bad() const {
  const double s = p_gb + p_bg;
  return s > 0.0 ? p_gb / s : 0.0;
}

double LossConfig::stationary_loss() const {
  switch (model) {
    case Model::None: return 0.0;
    case Model::Bernoulli: return p;
    case Model::GilbertElliott: {
      const double pb = stationary_bad();
      return (1.0 - pb) * loss_good + pb * loss_bad;
    }
  }
  return 0.0;
}

bool LinkConfig::impaired() const {
  const bool jitters = jitter.distribution != JitterConfig::Distribution::None && jitter.width_s > 0.0;
  return delay_s > 0.0 || jitters || loss.stationary_loss() > 0.0 || duplicate_p > 0.0 || reorder.p > 0.0;
}

namespace {

using config::Schema;

/// The root of a links file: every key is a link.
struct LinksFile {
  std::map<std::string, LinkConfig> links;
};

constexpr double kMaxDelay = 10.0;  // [s]
constexpr const char* kWhyDelay = "a link 10 s late is broken, not slow (the presets use milliseconds).";

Schema<JitterConfig> jitter_schema() {
  using J = JitterConfig;
  using D = J::Distribution;
  Schema<J> s("jitter");
  s.choice("distribution", &J::distribution, {{"none", D::None}, {"uniform", D::Uniform}, {"normal", D::Normal}})
      .required().doc("none; uniform: delay + U[−width, width]; normal: delay + N(0, width²), clamped at 0.");
  s.number("width_s", &J::width_s).unit("s").ge(0).le(kMaxDelay).why(kWhyDelay)
      .when("distribution", {"uniform", "normal"}).required()
      .doc("Half-width (uniform) or standard deviation (normal).");
  return s;
}

Schema<LossConfig> loss_schema() {
  using L = LossConfig;
  using M = L::Model;
  Schema<L> s("loss");
  const char* why = "a probability.";
  s.choice("model", &L::model, {{"none", M::None}, {"bernoulli", M::Bernoulli}, {"gilbert_elliott", M::GilbertElliott}})
      .required().doc("none; bernoulli: each sample lost with p; gilbert_elliott: a good/bad Markov chain.");
  s.number("p", &L::p).ge(0).le(1).why(why).when("model", {"bernoulli"}).required().doc("Loss probability.");
  s.number("p_gb", &L::p_gb).ge(0).le(1).why(why).when("model", {"gilbert_elliott"}).required()
      .doc("P(good → bad) per sample.");
  s.number("p_bg", &L::p_bg).ge(0).le(1).why(why).when("model", {"gilbert_elliott"}).required()
      .doc("P(bad → good) per sample.");
  s.number("loss_good", &L::loss_good).ge(0).le(1).why(why).when("model", {"gilbert_elliott"})
      .doc("Loss probability in the good state.");
  s.number("loss_bad", &L::loss_bad).ge(0).le(1).why(why).when("model", {"gilbert_elliott"})
      .doc("Loss probability in the bad state.");
  return s;
}

Schema<ReorderConfig> reorder_schema() {
  using R = ReorderConfig;
  Schema<R> s("reordering");
  s.number("p", &R::p).ge(0).le(1).why("a probability.").doc("Probability that a copy skips the in-order queue…");
  s.number("extra_delay_s", &R::extra_delay_s).unit("s").ge(0).le(kMaxDelay).why(kWhyDelay)
      .doc("…and arrives this much later (required when p > 0).");
  s.check([](const R& r, const config::Check& c) {
    if (r.p > 0.0 && !c.given("extra_delay_s"))
      c.fail("extra_delay_s", config::format_number(r.extra_delay_s), "required when reorder.p > 0");
  });
  return s;
}

Schema<LinkConfig> build_link_schema() {
  using C = LinkConfig;
  Schema<C> s("<link>");
  s.number("delay_s", &C::delay_s).unit("s").ge(0).le(kMaxDelay).why(kWhyDelay).doc("Fixed one-way delay added on arrival.");
  s.sub("jitter", &C::jitter, jitter_schema());
  s.sub("loss", &C::loss, loss_schema());
  s.number("duplicate_p", &C::duplicate_p).ge(0).le(1).why("a probability.")
      .doc("Probability that a delivered sample arrives twice.");
  s.sub("reorder", &C::reorder, reorder_schema());
  return s;
}

const Schema<LinksFile>& file_schema() {
  static const Schema<LinksFile> s = [] {
    Schema<LinksFile> f("a links file");
    f.entries(&LinksFile::links, link_schema(), "<link>")
        .non_empty()
        .name_into(&LinkConfig::name)
        .doc("a link name mapped to its impairments; `name:` alone is an unimpaired link");
    return f;
  }();
  return s;
}

std::map<std::string, LinkConfig> decode_links(const config::Document& doc) {
  LinksFile f;
  try {
    config::decode(file_schema(), doc, f);
  } catch (const config::Error& e) {
    throw LinkConfigError(e);
  }
  return f.links;
}

}  // namespace

const config::Schema<LinkConfig>& link_schema() {
  static const Schema<LinkConfig> s = build_link_schema();
  return s;
}

void validate(const LinkConfig& c, const std::string& file) {
  const config::Context ctx{nullptr, file, {}};
  try {
    link_schema().validate(c, ctx, c.name);
  } catch (const config::Error& e) {
    throw LinkConfigError(e);
  }
}

std::map<std::string, LinkConfig> parse_links(const std::string& text, const std::string& file) {
  try {
    return decode_links(config::Document::parse(text, file));
  } catch (const LinkConfigError&) {
    throw;
  } catch (const config::Error& e) {
    throw LinkConfigError(e);
  }
}

std::map<std::string, LinkConfig> load_links_file(const std::filesystem::path& file) {
  try {
    return decode_links(config::Document::load(file));
  } catch (const LinkConfigError&) {
    throw;
  } catch (const config::Error& e) {
    throw LinkConfigError(e);
  }
}

LinkConfig load_link(const std::filesystem::path& file, const std::string& link) {
  auto links = load_links_file(file);
  const auto it = links.find(link);
  if (it == links.end()) {
    std::string have;
    for (const auto& [k, v] : links) have += (have.empty() ? "" : ", ") + k;
    throw LinkConfigError(file.string(), 0, link, std::nullopt, "no such link in the file (there: " + have + ")");
  }
  return it->second;
}

config::Kind kind() {
  return config::make_kind<LinksFile>(
      "links", "Links", "`deploy/links/*.yaml`",
      "Emulated link impairments, by link name; an experiment names the file and the link its "
      "states and its commands travel on (`links:`). Impairments are applied on the receiving side, "
      "seeded, identical on both DDS vendors; in lockstep, delays count in whole steps. Every key "
      "of a link is optional and defaults to no impairment.",
      file_schema(), [] { return LinksFile{}; }, [](const std::filesystem::path& p) { (void)load_links_file(p); });
}

}  // namespace dcalnet::linkemu
