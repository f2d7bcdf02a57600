#pragma once
// The command-line options every read-only tool shares (watch, record, topic, node): which
// domains, which vendor, which QoS and transport files — taken from an experiment file when one is
// given (the same files its services use), else the defaults of this build's deploy/ folder.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "web/dds_tap.hpp"

namespace dcalnet::web {

struct TapCli {
  std::filesystem::path experiment;
  std::optional<int> control_domain, telemetry_domain;
  std::string dds;  ///< "" = $DCALNET_DDS or cyclone
  std::filesystem::path qos, transport;
  std::vector<std::string> domains;
};

void add_tap_options(CLI::App& app, TapCli& o, bool with_domains = true);
/// Throws std::invalid_argument naming the option and value on bad input.
TapOptions resolve(const TapCli& o);

}  // namespace dcalnet::web
