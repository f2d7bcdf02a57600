#pragma once
// Running the system tools the hosts layer is built on (iproute2's `ip`, nftables' `nft`, `ssh`)
// and reading what they printed. posix_spawn, not fork: the launcher has DDS threads, and
// posix_spawn is safe in a multithreaded process; stdout and stderr are read concurrently (poll)
// so that a chatty tool cannot block on a full pipe.
//
// Why the tools and not libnftables/libmnl: a namespace switch is per thread (setns), the tools'
// `-n NS` / `ip netns exec` do it in their own process, and their error messages ("RTNETLINK
// answers: File exists") go straight into ours.
#include <spawn.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace dcalnet::hosts {

struct ToolResult {
  int code = -1;        ///< exit code; 128 + signal if it was killed
  std::string out, err;
  bool ok() const { return code == 0; }
};

class ToolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs argv (argv[0] looked up in $PATH, then /usr/sbin and /sbin, where ip and nft live) with
/// `input` on its stdin; waits for it. Throws ToolError only if it cannot be started.
ToolResult run_tool(const std::vector<std::string>& argv, const std::string& input = "");

/// run_tool, and throws ToolError("<command>: <stderr> (exit N)") unless it exited 0.
std::string check_tool(const std::vector<std::string>& argv, const std::string& input = "");

/// The command line as one shell-quoted string (messages, logs, ssh's remote command).
std::string shell_join(const std::vector<std::string>& argv);
std::string shell_quote(const std::string& s);

/// Resolves a program as run_tool does ("" if not found).
std::string find_tool(const std::string& name);

/// posix_spawn attributes for a child of ours: no signal blocked and SIGPIPE/INT/TERM/HUP/CHLD at
/// their defaults (the caller may block them on a signal thread, or ignore SIGPIPE), plus `flags`
/// (e.g. POSIX_SPAWN_SETSID). The caller destroys `attr`.
void init_child_spawnattr(posix_spawnattr_t& attr, short flags = 0);

}  // namespace dcalnet::hosts
