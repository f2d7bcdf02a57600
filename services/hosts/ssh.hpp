#pragma once
// Commands for services on real machines (a hosts file of kind ssh). Nothing here runs them: the
// launcher spawns these command lines like any local child.
//
//   copy_to(h, files, run)   scp -q -o BatchMode=yes FILES user@host:<work_dir>/<run>/
//   start(h, run, argv)      ssh -o BatchMode=yes -tt user@host 'cd <work_dir>/<run> && exec <bin_dir>/prog …'
//   fetch(h, run, dest)      scp -q -r -o BatchMode=yes user@host:<work_dir>/<run>/logs DEST
//
// Why -tt: the remote service then has a terminal whose hangup (SIGHUP) it receives when the local
// ssh ends — the launcher stopping it, or dying — so no remote process outlives its run. BatchMode
// makes a missing key an error at once instead of a password prompt that would hang the launch.
// Remote paths are relative to the remote user's home (the hosts file refuses anything else);
// the program is <bin_dir>/<name>, or <name> looked up in the remote PATH when bin_dir is "".
#include <string>
#include <vector>

#include "hosts/hosts_file.hpp"

namespace dcalnet::hosts {

/// The remote run folder of `run` (a name, no '/'): <work_dir>/<run>.
std::string remote_run_dir(const Host& h, const std::string& run);

std::vector<std::string> ssh_copy_to(const Host& h, const std::vector<std::string>& local_files,
                                     const std::string& run);
/// argv[0] is a program name (dcalnet-plant); the rest are its arguments, paths in them relative
/// to the remote run folder.
std::vector<std::string> ssh_start(const Host& h, const std::string& run, const std::vector<std::string>& argv);
std::vector<std::string> ssh_fetch(const Host& h, const std::string& run, const std::string& what,
                                   const std::string& local_dest);

}  // namespace dcalnet::hosts
