#pragma once
// What every dcalnet service shares that needs no DDS: the launcher's command-line contract,
// logging setup, and the stop flag raised by SIGINT/SIGTERM.
//
//   dcalnet-<service> --experiment <run>/experiment.yaml [--dds cyclone|fastdds] [--out <run>]
//                     [--log-level trace|debug|info|warn|error|critical|off] [--version]
//
// Exit codes: the one table of every dcalnet program (common/core/exit_codes.hpp, printed by
// --help): 0 completed (or stopped on request), 1 failed at run time, 2 bad input (command line,
// experiment file, scenario, environment) — the message names file/key/value.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "core/exit_codes.hpp"

namespace CLI {
class App;
}

namespace dcalnet::svc {

inline constexpr int kExitOk = kExitCompleted;
inline constexpr int kExitFailed = dcalnet::kExitFailed;
inline constexpr int kExitBadInput = dcalnet::kExitBadInput;

struct ServiceOptions {
  std::string service;                 ///< "planner" | "controller" | …
  std::filesystem::path experiment;    ///< --experiment (required)
  std::optional<std::string> dds;      ///< --dds: backend override for this process
  std::filesystem::path out;           ///< --out: run folder ("" = the experiment file's folder)
  std::string log_level = "info";      ///< --log-level
};

/// Parses the contract above. `add_flags` lets a service add its own options to the parser (e.g.
/// telemetry's --record, fault-injection flags of the experiment's extra_args); anything unknown
/// is an error, and so is a --log-level that is not a level. Returns std::nullopt after printing
/// --help or --version (the caller exits 0); throws std::invalid_argument with the parser's message
/// (naming the option and the value) on bad input.
std::optional<ServiceOptions> parse_options(const std::string& service, int argc, char** argv,
                                            const std::function<void(CLI::App&)>& add_flags = {});

/// Sets the default spdlog logger to stderr with a "[service]" prefix at the given level;
/// throws std::invalid_argument naming the level if unknown.
void setup_logging(const std::string& service, const std::string& level);

/// Installs SIGINT/SIGTERM handlers that raise stop_requested() (async-signal-safe: an atomic).
void install_stop_signals();
bool stop_requested();
/// SIGINT/SIGTERM received so far. A stop path that waits (telemetry acknowledgments) gives up
/// when this grows while it waits: the launcher's SIGTERM after its Stop means "stop now", and
/// its SIGKILL follows term_grace_s later.
int stop_signals();
/// For tests and in-process runs: raise or clear the flag by hand.
void request_stop();
void clear_stop();

}  // namespace dcalnet::svc
