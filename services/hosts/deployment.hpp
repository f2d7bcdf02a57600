#pragma once
// A deployment: the hosts of a hosts file, up for as long as this process needs them.
//
// Namespace hosts are made and removed by a guardian process (dcalnet-hosts-guardian, beside the
// other programs), never by this one: it is spawned in a session of its own, holds the read end of
// a pipe whose write end only this process has, and removes every namespace when that pipe closes
// — on down(), on a normal exit, on an exception, on SIGKILL of this process alike. If the guardian
// itself is SIGKILLed, the next up() (of anyone) finds the left-over (owner and guardian dead, see
// netns.hpp) and removes it first.
//
// `dcalnet hosts up FILE` makes a standalone deployment instead (the guardian is its own owner and
// lives until `dcalnet hosts down FILE`); Deployment::up() of the same file then attaches to it and
// leaves it up on exit.
//
// For ssh hosts nothing is made: the deployment only builds the commands (ssh.hpp).
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hosts/hosts_file.hpp"
#include "hosts/netns.hpp"

namespace dcalnet::hosts {

struct UpOptions {
  std::filesystem::path bin_dir;  ///< where dcalnet-hosts-guardian is ("" = beside this program)
  std::chrono::milliseconds timeout{30000};  ///< for the guardian to report the hosts up
  bool attach = true;             ///< reuse a standalone deployment of the same file if one is up
};

class Deployment {
 public:
  /// Brings the hosts up (netns) or prepares the commands (ssh). Throws HostsError with the
  /// guardian's message if the namespaces cannot be made.
  static std::unique_ptr<Deployment> up(const HostsFile& h, const UpOptions& o = {});
  /// down() unless attached to a standalone deployment.
  ~Deployment();
  Deployment(const Deployment&) = delete;
  Deployment& operator=(const Deployment&) = delete;

  /// Removes the namespaces now (the guardian does it and exits); idempotent. Returns the problems
  /// the guardian reported (empty when everything went).
  std::vector<std::string> down();

  const HostsFile& file() const { return file_; }
  bool netns() const { return file_.kind == HostsKind::Netns; }
  bool attached() const { return attached_; }
  const DeploymentState& state() const { return state_; }  ///< netns only
  const NetnsPlan& plan() const { return state_.plan; }    ///< netns only
  /// Lines about left-overs the guardian removed before making these hosts.
  const std::vector<std::string>& cleaned() const { return cleaned_; }

  /// The namespace of a host (netns), HostsError if none.
  const std::string& namespace_of(const std::string& host) const;
  /// The host a service (or "launcher") runs on, HostsError if placed nowhere.
  const Host& host_of(const std::string& service) const;
  /// The host's generated DDS transport profile (a file in the state folder; netns only).
  std::filesystem::path transport_file(const std::string& host) const;

  /// The command line that runs `argv` (a local program and its arguments) on `service`'s host:
  /// `ip netns exec <ns> argv...` for a namespace host (the process keeps its PID: ip execs it).
  std::vector<std::string> command_for(const std::string& service,
                                       const std::vector<std::string>& argv) const;

  /// Moves the calling thread into the launcher's host (netns; a no-op for ssh deployments, where
  /// the launcher's host is this machine). Call before opening any DDS participant.
  void enter_launcher_host();
  /// Moves the thread that entered back to the namespace it came from (down() does it first: a
  /// process still inside a host when the guardian removes it would be killed with the services).
  /// Returns "" or the problem.
  std::string leave_launcher_host();

 private:
  explicit Deployment(HostsFile h) : file_(std::move(h)) {}

  HostsFile file_;
  DeploymentState state_;
  std::vector<std::string> cleaned_;
  bool attached_ = false;
  bool down_ = false;
  pid_t guardian_ = -1;
  int watch_fd_ = -1;   ///< write end of the guardian's watch pipe
  int report_fd_ = -1;  ///< read end of its report pipe (the down report)
  int home_ns_fd_ = -1; ///< the network namespace enter_launcher_host() left
};

/// Where dcalnet-hosts-guardian is: `bin_dir`, else $DCALNET_BIN_DIR, else beside this program.
std::filesystem::path guardian_program(const std::filesystem::path& bin_dir = {});

/// `dcalnet hosts up FILE`: a standalone deployment (its guardian detached, owner of itself).
DeploymentState up_standalone(const HostsFile& h, const std::filesystem::path& bin_dir,
                              std::vector<std::string>* cleaned = nullptr);
/// `dcalnet hosts down FILE`: stops the standalone deployment of that file (SIGTERM to its
/// guardian, which removes everything), or removes it itself if the guardian is gone. Returns
/// false if none was up.
bool down_standalone(const HostsFile& h, std::vector<std::string>* lines = nullptr);

}  // namespace dcalnet::hosts
