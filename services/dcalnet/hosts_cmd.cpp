// dcalnet hosts: namespace hosts on this machine, by hand.
//   dcalnet hosts up FILE        make the hosts of FILE (they stay until `down`; `launch --hosts
//                                FILE` then runs on them and leaves them up)
//   dcalnet hosts down FILE      remove them
//   dcalnet hosts status         every deployment on this machine (live or left-over)
//   dcalnet hosts clean          remove left-overs of crashed runs (also done by every `up`)
//   dcalnet hosts exec FILE HOST -- CMD...   run CMD inside a host of FILE's standalone deployment
//   dcalnet hosts check FILE     validate FILE and print the placement and addresses
#include <spdlog/spdlog.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/exit_codes.hpp"
#include "hosts/deployment.hpp"
#include "hosts/hosts_file.hpp"
#include "hosts/netns.hpp"
#include "hosts/tool.hpp"
#include "hosts/transport_profile.hpp"
#include "subcommand.hpp"

namespace dcalnet::cli {

namespace {

struct HostsArgs {
  std::string file;
  std::string host;
  std::vector<std::string> command;
  std::string bin_dir;
};

int with_file(const HostsArgs& a, const std::function<int(const hosts::HostsFile&)>& body) {
  hosts::HostsFile h;
  try {
    h = hosts::load_hosts(a.file);
  } catch (const hosts::HostsError& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  }
  try {
    return body(h);
  } catch (const std::exception& e) {
    spdlog::error("hosts: {}", e.what());
    return kExitFailed;
  }
}

void print_placement(const hosts::HostsFile& h, const hosts::NetnsPlan* plan) {
  for (const auto& host : h.hosts) {
    std::string services;
    for (const auto& s : host.services) services += (services.empty() ? "" : ", ") + s;
    const std::string where = plan ? plan->find(host.name)->ns : (host.ssh.empty() ? "this machine" : host.ssh);
    std::printf("  %-13s %-15s %-6s %-28s %s\n", host.name.c_str(), host.address.c_str(),
                host.interface.c_str(), where.c_str(), services.c_str());
  }
}

int up(const HostsArgs& a) {
  return with_file(a, [&](const hosts::HostsFile& h) {
    std::vector<std::string> cleaned;
    const auto st = hosts::up_standalone(h, a.bin_dir, &cleaned);
    for (const auto& c : cleaned) spdlog::warn("hosts: {}", c);
    std::printf("hosts of %s up (guardian pid %d; `dcalnet hosts down %s` removes them):\n",
                h.source.c_str(), st.guardian, a.file.c_str());
    print_placement(h, &st.plan);
    std::printf("  switch        %s\n", st.plan.switch_ns.c_str());
    std::printf("transport profiles: %s/\n", hosts::transport_file(st.owner, h.hosts.front().name).parent_path().c_str());
    return kExitCompleted;
  });
}

int down(const HostsArgs& a) {
  return with_file(a, [&](const hosts::HostsFile& h) {
    std::vector<std::string> lines;
    if (!hosts::down_standalone(h, &lines)) {
      spdlog::error("hosts: {} is not up (no `dcalnet hosts up` of it on this machine)", h.source.string());
      return kExitFailed;
    }
    for (const auto& l : lines) std::printf("%s\n", l.c_str());
    return kExitCompleted;
  });
}

int status() {
  std::vector<std::string> problems;
  const auto states = hosts::read_states(&problems);
  for (const auto& p : problems) spdlog::warn("hosts: {}", p);
  if (states.empty()) std::printf("no deployments on this machine\n");
  for (const auto& s : states) {
    std::printf("%s: owner %d, guardian %d, %s, %s, made %s\n", s.hosts_file.c_str(), s.owner,
                s.guardian, s.standalone ? "standalone" : "for a launch",
                s.alive() ? "live" : "LEFT-OVER (owner and guardian gone)", s.created.c_str());
    for (const auto& h : s.plan.hosts)
      std::printf("  %-13s %-15s %s\n", h.host.c_str(), h.address.c_str(), h.ns.c_str());
  }
  for (const auto& l : hosts::find_leftovers())
    if (!l.has_state)
      for (const auto& ns : l.namespaces) std::printf("left-over namespace %s (%s)\n", ns.c_str(), l.why.c_str());
  return kExitCompleted;
}

int clean() {
  const auto lines = hosts::clean_leftovers(hosts::find_leftovers());
  if (lines.empty()) std::printf("no left-overs\n");
  for (const auto& l : lines) std::printf("%s\n", l.c_str());
  return kExitCompleted;
}

int exec_in(const HostsArgs& a) {
  return with_file(a, [&](const hosts::HostsFile& h) {
    if (!h.find(a.host)) {
      spdlog::error("hosts: {}: no host '{}'", h.source.string(), a.host);
      return kExitBadInput;
    }
    for (const auto& s : hosts::read_states()) {
      if (!s.standalone || s.hosts_file != h.source.string() || !s.alive()) continue;
      std::vector<std::string> argv{"ip", "netns", "exec", s.plan.find(a.host)->ns};
      argv.insert(argv.end(), a.command.begin(), a.command.end());
      const auto r = hosts::run_tool(argv);
      std::fputs(r.out.c_str(), stdout);
      std::fputs(r.err.c_str(), stderr);
      return r.code;
    }
    spdlog::error("hosts: {} is not up (`dcalnet hosts up {}` first)", h.source.string(), a.file);
    return kExitFailed;
  });
}

int check(const HostsArgs& a) {
  return with_file(a, [&](const hosts::HostsFile& h) {
    std::printf("%s: %s, %zu hosts\n", h.source.c_str(), std::string(hosts::to_string(h.kind)).c_str(),
                h.hosts.size());
    print_placement(h, nullptr);
    return kExitCompleted;
  });
}

}  // namespace

void register_hosts(CLI::App& root, Registry& reg) {
  auto a = std::make_shared<HostsArgs>();
  CLI::App* sub = root.add_subcommand("hosts", "Namespace hosts on this machine: up, down, status, clean");
  sub->require_subcommand(1);
  const auto file_cmd = [&](const char* name, const char* help, int (*fn)(const HostsArgs&)) {
    CLI::App* c = sub->add_subcommand(name, help);
    c->add_option("file", a->file, "hosts file (e.g. deploy/hosts/netns-3.yaml)")->required();
    c->add_option("--bin-dir", a->bin_dir, "where dcalnet-hosts-guardian is (default: beside dcalnet)");
    reg.push_back({c, [a, fn] { return fn(*a); }});
    return c;
  };
  file_cmd("up", "Make the hosts of FILE (they stay until `down`)", up);
  file_cmd("down", "Remove the hosts of FILE", down);
  file_cmd("check", "Validate FILE and print the placement", check);
  CLI::App* ex = file_cmd("exec", "Run a command inside a host of FILE (after `up`)", exec_in);
  ex->add_option("host", a->host, "host name")->required();
  ex->add_option("command", a->command, "the command (after --)")->required();
  CLI::App* st = sub->add_subcommand("status", "List the deployments on this machine");
  reg.push_back({st, [] { return status(); }});
  CLI::App* cl = sub->add_subcommand("clean", "Remove left-overs of crashed runs");
  reg.push_back({cl, [] { return clean(); }});
}

}  // namespace dcalnet::cli
