#include "hosts/ssh.hpp"

#include "hosts/tool.hpp"

namespace dcalnet::hosts {

namespace {

void check_ssh(const Host& h) {
  if (h.ssh.empty()) throw HostsError("host '" + h.name + "' has no ssh target (it is this machine)");
}

void check_run(const std::string& run) {
  if (run.empty() || run.find('/') != std::string::npos || run == "." || run == "..")
    throw HostsError("remote run folder name '" + run + "': must be one plain name");
}

const std::vector<std::string> kSshOptions = {"-o", "BatchMode=yes", "-o", "ConnectTimeout=10",
                                              "-o", "ServerAliveInterval=2", "-o", "ServerAliveCountMax=3"};

}  // namespace

std::string remote_run_dir(const Host& h, const std::string& run) {
  check_run(run);
  return h.work_dir.empty() ? run : h.work_dir + "/" + run;
}

std::vector<std::string> ssh_copy_to(const Host& h, const std::vector<std::string>& local_files,
                                     const std::string& run) {
  check_ssh(h);
  std::vector<std::string> argv{"scp", "-q"};
  argv.insert(argv.end(), kSshOptions.begin(), kSshOptions.end());
  argv.insert(argv.end(), local_files.begin(), local_files.end());
  // scp's remote side is a shell word: quote it (the folder was checked to hold no shell syntax).
  argv.push_back(h.ssh + ":" + remote_run_dir(h, run) + "/");
  return argv;
}

std::vector<std::string> ssh_start(const Host& h, const std::string& run, const std::vector<std::string>& argv) {
  check_ssh(h);
  if (argv.empty()) throw HostsError("ssh_start: empty command");
  if (argv[0].find('/') != std::string::npos)
    throw HostsError("ssh_start: '" + argv[0] + "' must be a program name (bin_dir says where it is)");
  std::vector<std::string> remote = argv;
  remote[0] = h.bin_dir.empty() ? argv[0] : h.bin_dir + "/" + argv[0];
  const std::string dir = remote_run_dir(h, run);
  const std::string script = "mkdir -p " + shell_quote(dir) + " && cd " + shell_quote(dir) + " && exec " +
                             shell_join(remote);
  std::vector<std::string> cmd{"ssh"};
  cmd.insert(cmd.end(), kSshOptions.begin(), kSshOptions.end());
  cmd.insert(cmd.end(), {"-tt", h.ssh, script});
  return cmd;
}

std::vector<std::string> ssh_fetch(const Host& h, const std::string& run, const std::string& what,
                                   const std::string& local_dest) {
  check_ssh(h);
  if (what.empty() || what.front() == '/' || what.find("..") != std::string::npos)
    throw HostsError("ssh_fetch: '" + what + "' must be a path inside the remote run folder");
  std::vector<std::string> argv{"scp", "-q", "-r"};
  argv.insert(argv.end(), kSshOptions.begin(), kSshOptions.end());
  argv.push_back(h.ssh + ":" + remote_run_dir(h, run) + "/" + what);
  argv.push_back(local_dest);
  return argv;
}

}  // namespace dcalnet::hosts
