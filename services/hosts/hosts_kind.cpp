#include "hosts/hosts_kind.hpp"

#include <yaml-cpp/yaml.h>

#include "hosts/hosts_file.hpp"

namespace dcalnet::hosts {

config::Kind kind() {
  config::Kind k;
  k.name = "hosts";
  k.title = "Hosts file";
  k.where = "deploy/hosts/*.yaml";
  k.about =
      "Places every service, and the launcher's own participants, on a host (`dcalnet launch EXP --hosts "
      "FILE`, `dcalnet hosts up|down|check FILE`). `kind: netns`: hosts are network namespaces of this "
      "machine, made and removed around the run, with private addresses from `network.subnet` in host "
      "order; `kind: ssh`: real machines, started over ssh (the launcher's host has no `ssh`). Host "
      "names: 1..13 characters `[a-z0-9-]`, starting with a letter (they become interface names). Every "
      "service is placed at most once, the launcher exactly once. Checked by the hosts loader "
      "(services/hosts/hosts_file.hpp), with the same messages.";
  // A hosts file has a map of hosts and at most `kind` and `network` beside it (a bad `kind`
  // value is still this kind: the loader names it).
  k.score = [](const config::Document& d) {
    const YAML::Node& r = d.root();
    if (!r.IsMap() || !r["hosts"]) return 0;
    int known = 0;
    for (const auto& kv : r) {
      const std::string key = kv.first.Scalar();
      if (key != "kind" && key != "network" && key != "hosts") return 0;
      ++known;
    }
    return 100 + known;  // `hosts` and nothing but these three keys: no other kind looks like that
  };
  k.check = [](const std::filesystem::path& p) {
    try {
      (void)load_hosts(p);
    } catch (const HostsError& e) {
      throw config::Error(e.what());  // already "file:line: key = 'value': reason"
    }
  };
  k.reference = [] {
    return std::string(
        "| key | type | default | allowed | meaning |\n| --- | --- | --- | --- | --- |\n"
        "| `kind` | choice | required | netns \\| ssh | Namespaces of this machine, or real machines over ssh. |\n"
        "| `network.subnet` | text | required (netns) | a.b.c.d/len, len in [8, 30], private | netns only: the "
        "hosts' addresses, .1, .2, … in host order. |\n"
        "| `hosts` | map of names | required | at least one host | The hosts, in file order. |\n"
        "| `hosts.<name>.services` | list of text | required (may be `[]`) | planner \\| controller \\| plant \\| "
        "monitor \\| telemetry \\| launcher | What runs on this host; each at most once, the launcher exactly "
        "once. |\n"
        "| `hosts.<name>.address` | text | required (ssh) | dotted IPv4 | ssh only: the address its DDS traffic "
        "uses. |\n"
        "| `hosts.<name>.interface` | text | required (ssh) | an interface name | ssh only: its network "
        "interface. |\n"
        "| `hosts.<name>.ssh` | text | required (ssh, but the launcher's host) | user@host (letters, digits, . - _ @ "
        ":) | ssh only: how to reach it; none on the launcher's host (this machine). |\n"
        "| `hosts.<name>.bin_dir` | text | `\"\"` (PATH) | relative, inside the remote home | ssh only (remote "
        "hosts): where dcalnet-<service> are. |\n"
        "| `hosts.<name>.work_dir` | text | `dcalnet-runs` | relative, inside the remote home | ssh only (remote "
        "hosts): remote run folders go under it. |\n");
  };
  return k;
}

}  // namespace dcalnet::hosts
