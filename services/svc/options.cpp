#include "svc/options.hpp"

#include <atomic>
#include <csignal>
#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace dcalnet::svc {
namespace {
// Lock-free so that the signal handler may touch it.
std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signals{0};
static_assert(std::atomic<bool>::is_always_lock_free);
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int /*sig*/) {
  g_stop.store(true, std::memory_order_relaxed);
  g_stop_signals.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

std::optional<ServiceOptions> parse_options(const std::string& service, int argc, char** argv,
                                            const std::function<void(CLI::App&)>& add_flags) {
  ServiceOptions o;
  o.service = service;
  CLI::App app{"dcalnet " + service + " service (spawned by `dcalnet launch`)", "dcalnet-" + service};
  std::string experiment, out;
  app.add_option("--experiment", experiment, "the run's resolved experiment.yaml")->required();
  app.add_option("--dds", o.dds, "DDS backend of this process: cyclone | fastdds")
      ->check(CLI::IsMember({"cyclone", "fastdds"}));
  app.add_option("--out", out, "run folder (default: the experiment file's folder)");
  app.add_option("--log-level", o.log_level, "trace | debug | info | warn | error | critical | off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  app.set_version_flag("--version", "dcalnet-" + service + " (part of dcalnet; see dcalnet --version)");
  if (add_flags) add_flags(app);
  app.allow_extras(false);
  app.footer(kExitCodeHelp);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return std::nullopt;
  } catch (const CLI::CallForVersion& v) {
    std::cout << v.what() << "\n";
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    throw std::invalid_argument("dcalnet-" + service + ": " + e.what());  // exit 2, not CLI11's code
  }
  o.experiment = experiment;
  o.out = out.empty() ? o.experiment.parent_path() : std::filesystem::path(out);
  return o;
}

void setup_logging(const std::string& service, const std::string& level) {
  const auto lvl = spdlog::level::from_str(level);
  // from_str maps unknown names to "off": only accept "off" when it was asked for.
  if (lvl == spdlog::level::off && level != "off") {
    throw std::invalid_argument("--log-level = '" + level +
                                "': expected trace | debug | info | warn | error | critical | off");
  }
  auto logger = spdlog::stderr_color_mt(service);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%n] %^%l%$ %v");
  logger->set_level(lvl);
  spdlog::set_default_logger(logger);
}

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking waits wake up with EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop.load(std::memory_order_relaxed); }
int stop_signals() { return g_stop_signals.load(std::memory_order_relaxed); }
void request_stop() { g_stop.store(true, std::memory_order_relaxed); }
void clear_stop() { g_stop.store(false, std::memory_order_relaxed); }

}  // namespace dcalnet::svc
