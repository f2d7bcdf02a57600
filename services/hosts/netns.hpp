#pragma once
// Namespace hosts on this machine: the plan (names, addresses), creating and removing it, and the
// state that lets a later run find and remove what a crashed one left.
//
//   switch namespace  dcalnet-<owner>-switch : bridge br0, one port p-<host> per host
//   host namespaces   dcalnet-<owner>-<host> : lo, dcn0 (veth to p-<host>) with the host's address
//
// <owner> is the PID of the process the deployment lives for (the launcher; for `dcalnet hosts
// up`, the guardian itself). Nothing is created in the root namespace: each veth is created with
// its two ends directly in their namespaces, so a left-over can never be a stray root interface.
// IPv6 is off inside (no router solicitations or MLD reports: the captured traffic is only ours),
// and every host knows every other host's MAC address (permanent neighbour entries: no ARP).
//
// State: <state_dir>/<owner>.json (owner and guardian PIDs with their start times, the plan,
// the hosts file) and <state_dir>/<owner>/<host>.transport.yaml. A deployment is a left-over when
// neither its owner nor its guardian is alive (a PID counts only with the start time it had when
// the deployment was made, so a recycled PID is not mistaken for the owner).
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hosts/hosts_file.hpp"

namespace dcalnet::hosts {

inline constexpr const char* kNamespacePrefix = "dcalnet-";

struct NetnsHost {
  std::string host;       ///< name in the hosts file
  std::string ns;         ///< dcalnet-<owner>-<host>
  std::string interface;  ///< dcn0
  std::string port;       ///< p-<host>: its veth end in the switch namespace
  std::string address;    ///< e.g. 10.77.0.1
  int prefix_len = 24;
};

struct NetnsPlan {
  pid_t owner = -1;
  std::string switch_ns;          ///< dcalnet-<owner>-switch
  std::vector<NetnsHost> hosts;   ///< in hosts-file order
  const NetnsHost* find(const std::string& host) const;
  std::vector<std::string> namespaces() const;  ///< every namespace, the switch last
};

NetnsPlan make_plan(const HostsFile& h, pid_t owner);

/// What a state file records.
struct DeploymentState {
  NetnsPlan plan;
  pid_t owner = -1;
  std::uint64_t owner_start = 0;     ///< /proc/<pid>/stat starttime
  pid_t guardian = -1;
  std::uint64_t guardian_start = 0;
  bool standalone = false;           ///< made by `dcalnet hosts up` (lives until `hosts down`)
  std::string hosts_file;            ///< absolute path of the hosts file
  std::string created;               ///< ISO 8601 time

  /// The owner or the guardian is still the process that made this deployment.
  bool alive() const;
};

nlohmann::json to_json(const DeploymentState& s);
DeploymentState state_from_json(const nlohmann::json& j);

/// $DCALNET_HOSTS_STATE_DIR, else /run/dcalnet/hosts (tmpfs: a reboot forgets it with the
/// namespaces themselves).
std::filesystem::path state_dir();
std::filesystem::path state_file(pid_t owner);
std::filesystem::path transport_file(pid_t owner, const std::string& host);

/// Writes the state file atomically (temp file + rename).
void write_state(const DeploymentState& s);
/// Every state file that parses (a broken one is reported in `problems`).
std::vector<DeploymentState> read_states(std::vector<std::string>* problems = nullptr);

/// A process's start time (field 22 of /proc/<pid>/stat); nullopt if it does not exist.
std::optional<std::uint64_t> process_start_time(pid_t pid);
/// true if pid is alive and (start != 0) started at `start`.
bool same_process_alive(pid_t pid, std::uint64_t start);

/// Names of the namespaces in /run/netns.
std::vector<std::string> list_namespaces();

/// Creates every namespace, the bridge and the veths; throws ToolError/HostsError on failure,
/// after removing whatever it made.
void create_netns(const NetnsPlan& plan);
/// Kills the processes still inside (they can only be the deployment's own) and deletes every
/// namespace of the plan; returns the problems met (never throws). `spare` (the deployment's
/// owner, a launcher that may still have a thread inside) is never killed.
std::vector<std::string> destroy_netns(const NetnsPlan& plan, pid_t spare = 0);

struct Leftover {
  pid_t owner = -1;
  std::vector<std::string> namespaces;
  std::string why;          ///< "owner 1234 and guardian 1240 are gone", ...
  bool has_state = false;
};
/// Deployments (state files and dcalnet-<pid>-* namespaces) whose owner and guardian are dead.
std::vector<Leftover> find_leftovers();
/// Removes them (namespaces, transport files, state); returns one line per thing removed or failed.
std::vector<std::string> clean_leftovers(const std::vector<Leftover>& l);

/// Brings the calling thread into a host's namespace (setns); sockets it opens afterwards, and
/// threads it starts, live there. Throws HostsError naming the namespace.
void enter_namespace(const std::string& ns);

}  // namespace dcalnet::hosts
