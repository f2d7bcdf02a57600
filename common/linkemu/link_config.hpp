#pragma once
// Configuration of one emulated link, and its YAML loader (deploy/links/*.yaml).
//
// A links file maps link names to impairments; every key is optional and defaults to "no
// impairment", but an unknown key or an out-of-range value is a LinkConfigError (a config::Error:
// "file:line: link.key = 'value': reason"). The schema is declared once in link_config.cpp
// (common/config); every key with its range: docs/CONFIG.md.
//
//   state:
//     delay_s: 0.002                    # fixed one-way delay added on arrival [s], >= 0
//     jitter: {distribution: uniform, width_s: 0.001}   # none | uniform (±width) | normal (σ)
//     loss: {model: bernoulli, p: 0.05} # none | bernoulli | gilbert_elliott
//     # loss: {model: gilbert_elliott, p_gb: 0.01, p_bg: 0.25, loss_good: 0.0, loss_bad: 1.0}
//     duplicate_p: 0.0                  # probability that a delivered sample arrives twice
//     reorder: {p: 0.0, extra_delay_s: 0.0}  # probability a copy skips the in-order queue, + delay
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include "config/config.hpp"

namespace dcalnet::linkemu {

struct JitterConfig {
  enum class Distribution { None, Uniform, Normal };
  Distribution distribution = Distribution::None;
  /// Uniform: half-width a (delay + U[−a, a]); Normal: standard deviation σ. [s], >= 0.
  /// The total delay is clamped at 0, so keep delay_s >= a (uniform) or >= ~5σ (normal) if the
  /// mean must stay at delay_s.
  double width_s = 0.0;
  bool operator==(const JitterConfig&) const = default;
};

struct LossConfig {
  enum class Model { None, Bernoulli, GilbertElliott };
  Model model = Model::None;
  double p = 0.0;          ///< Bernoulli loss probability
  double p_gb = 0.0;       ///< Gilbert–Elliott: P(good → bad) per sample
  double p_bg = 0.0;       ///< Gilbert–Elliott: P(bad → good) per sample
  double loss_good = 0.0;  ///< loss probability in the good state
  double loss_bad = 1.0;   ///< loss probability in the bad state

  /// Stationary P(bad) = p_gb / (p_gb + p_bg) (0 if the chain never leaves "good").
  double stationary_bad() const;
  /// Long-run loss fraction the model produces.
  double stationary_loss() const;
  bool operator==(const LossConfig&) const = default;
};

struct ReorderConfig {
  double p = 0.0;              ///< probability that a copy is taken out of the in-order queue
  double extra_delay_s = 0.0;  ///< added to that copy's delay [s], >= 0
  bool operator==(const ReorderConfig&) const = default;
};

struct LinkConfig {
  std::string name;            ///< link name; part of the RNG key, so it changes the pattern
  double delay_s = 0.0;
  JitterConfig jitter;
  LossConfig loss;
  double duplicate_p = 0.0;
  ReorderConfig reorder;

  bool impaired() const;       ///< false when every impairment is off (a pass-through link)
  bool operator==(const LinkConfig&) const = default;
};

/// A bad links file or link: the key starts with the link's name ("state.loss.p").
class LinkConfigError : public config::Error {
 public:
  using config::Error::Error;
  explicit LinkConfigError(const config::Error& e) : config::Error(e) {}
};

/// Throws LinkConfigError (file label, link, key, value) if a field is out of range.
void validate(const LinkConfig& c, const std::string& file_label = "<code>");

/// Every link of a YAML file, by name.
std::map<std::string, LinkConfig> load_links_file(const std::filesystem::path& file);
std::map<std::string, LinkConfig> parse_links(const std::string& yaml_text,
                                              const std::string& file_label);
/// One link of a file; a LinkConfigError naming file and link if absent.
LinkConfig load_link(const std::filesystem::path& file, const std::string& link);

/// The schema of one link, and the kind of file (`dcalnet check`, docs/CONFIG.md).
const config::Schema<LinkConfig>& link_schema();
config::Kind kind();

}  // namespace dcalnet::linkemu
