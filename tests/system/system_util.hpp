#pragma once
// Helpers of the multi-process tests: run folders, experiment files with private DDS domains,
// `dcalnet launch` as a supervised child (killed with its group if a test fails), /proc scans for
// the launcher's children, CSV and JSON readers.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "launcher/process.hpp"
#include "scenario/scenario.hpp"

namespace dcalnet::systest {

namespace fs = std::filesystem;

fs::path bin_dir();     ///< <build>/bin
fs::path source_dir();  ///< the source tree
/// A fresh folder for this test under <build>/test-runs/.
fs::path fresh_dir(const std::string& name);
/// Removes the folder when the test passed; a failed test's run folders stay for inspection.
class KeepOnFailure {
 public:
  explicit KeepOnFailure(fs::path dir) : dir_(std::move(dir)) {}
  ~KeepOnFailure();
  KeepOnFailure(const KeepOnFailure&) = delete;
  KeepOnFailure& operator=(const KeepOnFailure&) = delete;

 private:
  fs::path dir_;
};

void write_file(const fs::path& p, const std::string& text);
std::string read_file(const fs::path& p);
nlohmann::json read_json(const fs::path& p);

/// deploy/scenarios/<name>.yaml, optionally shortened (duration > 0), written into `dir`.
fs::path write_scenario(const fs::path& dir, const std::string& name, double duration,
                        scenario::Scenario* out = nullptr);

/// An experiment file in `dir` on the private domain pair (control, control + 1).
struct ExperimentSpec {
  std::string name;
  fs::path scenario_file;
  std::string law = "dcal";
  std::string mode = "lockstep";
  std::string backend = "cyclone";
  int control_domain = 0;
  std::string extra;  ///< more YAML (processes:, plant:, links: …)
};
fs::path write_experiment(const fs::path& dir, const ExperimentSpec& s);

/// `dcalnet launch` as a child of the test (own process group, PDEATHSIG): destroyed = killed.
class Launch {
 public:
  Launch(const fs::path& experiment, const fs::path& out, const std::vector<std::string>& extra = {});
  pid_t pid() const { return child_->pid(); }
  /// Waits for it to end; nullopt on timeout (the test then fails and the destructor kills).
  std::optional<launcher::ExitStatus> wait(std::chrono::seconds timeout);
  const fs::path& log() const { return log_; }
  std::string log_text() const { return read_file(log_); }
  /// Waits until its log contains `text`; false on timeout or if it exited first.
  bool wait_for_log(const std::string& text, std::chrono::seconds timeout);
  launcher::Child& child() { return *child_; }

 private:
  fs::path log_;
  std::unique_ptr<launcher::Child> child_;
};

struct ProcInfo {
  pid_t pid;
  std::string exe;  ///< basename of argv[0]
};
/// Live processes whose parent is `parent`.
std::vector<ProcInfo> children_of(pid_t parent);
/// Waits (bounded) until none of `pids` is alive; returns those still alive.
std::vector<pid_t> wait_gone(const std::vector<pid_t>& pids, std::chrono::milliseconds timeout);

/// A CSV file as its header and rows of fields (text kept as written: %.17g round-trips).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
Csv read_csv(const fs::path& p);

/// Column-by-column comparison; "" when identical, else a report of every differing column
/// (rows differing, first row, largest absolute difference).
std::string compare_csv(const Csv& a, const Csv& b);

/// The summary.json of a run folder printed as one line of the figures the tests talk about.
std::string summary_line(const nlohmann::json& s);

}  // namespace dcalnet::systest
