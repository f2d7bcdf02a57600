#include "hosts/netns.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "hosts/tool.hpp"

namespace dcalnet::hosts {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {
constexpr const char* kNetnsDir = "/run/netns";
constexpr const char* kBridge = "br0";

/// "dcalnet-<pid>-rest" → pid (nullopt if the name is not one of ours).
std::optional<pid_t> owner_of_namespace(const std::string& ns) {
  const std::string pre = kNamespacePrefix;
  if (ns.rfind(pre, 0) != 0) return std::nullopt;
  const auto dash = ns.find('-', pre.size());
  if (dash == std::string::npos || dash == pre.size()) return std::nullopt;
  const std::string digits = ns.substr(pre.size(), dash - pre.size());
  if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9)
    return std::nullopt;
  return static_cast<pid_t>(std::stol(digits));
}
}  // namespace

const NetnsHost* NetnsPlan::find(const std::string& host) const {
  for (const auto& h : hosts)
    if (h.host == host) return &h;
  return nullptr;
}

std::vector<std::string> NetnsPlan::namespaces() const {
  std::vector<std::string> v;
  for (const auto& h : hosts) v.push_back(h.ns);
  v.push_back(switch_ns);
  return v;
}

NetnsPlan make_plan(const HostsFile& h, pid_t owner) {
  if (h.kind != HostsKind::Netns)
    throw HostsError(h.source.string() + ": kind = '" + std::string(to_string(h.kind)) +
                     "': only netns hosts are made on this machine");
  NetnsPlan p;
  p.owner = owner;
  const std::string base = std::string(kNamespacePrefix) + std::to_string(owner) + "-";
  p.switch_ns = base + "switch";
  for (const auto& host : h.hosts) {
    if (host.name == "switch")
      throw HostsError(h.source.string() + ": hosts.switch: the name is taken by the switch namespace");
    p.hosts.push_back({host.name, base + host.name, kNetnsInterface, "p-" + host.name, host.address,
                       h.prefix_len});
  }
  return p;
}

// ---- state ------------------------------------------------------------------------------------

bool DeploymentState::alive() const {
  return same_process_alive(owner, owner_start) || same_process_alive(guardian, guardian_start);
}

json to_json(const DeploymentState& s) {
  json hosts = json::array();
  for (const auto& h : s.plan.hosts)
    hosts.push_back({{"host", h.host}, {"ns", h.ns}, {"interface", h.interface}, {"port", h.port},
                     {"address", h.address}, {"prefix_len", h.prefix_len}});
  return {{"owner", s.owner},           {"owner_start", s.owner_start},
          {"guardian", s.guardian},     {"guardian_start", s.guardian_start},
          {"standalone", s.standalone}, {"hosts_file", s.hosts_file},
          {"created", s.created},       {"switch_ns", s.plan.switch_ns},
          {"hosts", hosts}};
}

DeploymentState state_from_json(const json& j) {
  DeploymentState s;
  s.owner = j.at("owner").get<pid_t>();
  s.owner_start = j.at("owner_start").get<std::uint64_t>();
  s.guardian = j.at("guardian").get<pid_t>();
  s.guardian_start = j.at("guardian_start").get<std::uint64_t>();
  s.standalone = j.at("standalone").get<bool>();
  s.hosts_file = j.at("hosts_file").get<std::string>();
  s.created = j.at("created").get<std::string>();
  s.plan.owner = s.owner;
  s.plan.switch_ns = j.at("switch_ns").get<std::string>();
  for (const auto& h : j.at("hosts"))
    s.plan.hosts.push_back({h.at("host").get<std::string>(), h.at("ns").get<std::string>(),
                            h.at("interface").get<std::string>(), h.at("port").get<std::string>(),
                            h.at("address").get<std::string>(), h.at("prefix_len").get<int>()});
  return s;
}

fs::path state_dir() {
  if (const char* e = std::getenv("DCALNET_HOSTS_STATE_DIR"); e && *e) return fs::path(e);
  return fs::path("/run/dcalnet/hosts");
}
fs::path state_file(pid_t owner) { return state_dir() / (std::to_string(owner) + ".json"); }
fs::path transport_file(pid_t owner, const std::string& host) {
  return state_dir() / std::to_string(owner) / (host + ".transport.yaml");
}

void write_state(const DeploymentState& s) {
  std::error_code ec;
  fs::create_directories(state_dir(), ec);
  if (ec) throw HostsError("cannot create " + state_dir().string() + ": " + ec.message());
  const fs::path f = state_file(s.owner);
  const fs::path tmp = f.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << to_json(s).dump(2) << "\n";
    if (!out) throw HostsError("cannot write " + tmp.string());
  }
  fs::rename(tmp, f, ec);
  if (ec) throw HostsError("cannot rename " + tmp.string() + ": " + ec.message());
}

std::vector<DeploymentState> read_states(std::vector<std::string>* problems) {
  std::vector<DeploymentState> v;
  std::error_code ec;
  if (!fs::is_directory(state_dir(), ec)) return v;
  for (const auto& e : fs::directory_iterator(state_dir(), ec)) {
    if (e.path().extension() != ".json") continue;
    try {
      std::ifstream in(e.path());
      v.push_back(state_from_json(json::parse(in)));
    } catch (const std::exception& err) {
      if (problems) problems->push_back(e.path().string() + ": unreadable state: " + err.what());
    }
  }
  return v;
}

std::optional<std::uint64_t> process_start_time(pid_t pid) {
  if (pid <= 0) return std::nullopt;
  std::ifstream st("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(st, line)) return std::nullopt;
  const auto rp = line.rfind(')');
  if (rp == std::string::npos) return std::nullopt;
  std::istringstream rest(line.substr(rp + 2));
  std::string field;
  // Fields after the command: 3 state, 4 ppid, ... 22 starttime.
  for (int i = 3; i <= 22; ++i) {
    if (!(rest >> field)) return std::nullopt;
    if (i == 3 && (field == "Z" || field == "X")) return std::nullopt;  // a zombie is gone
  }
  try {
    return std::stoull(field);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

bool same_process_alive(pid_t pid, std::uint64_t start) {
  const auto t = process_start_time(pid);
  return t && (start == 0 || *t == start);
}

std::vector<std::string> list_namespaces() {
  std::vector<std::string> v;
  std::error_code ec;
  if (!fs::is_directory(kNetnsDir, ec)) return v;
  for (const auto& e : fs::directory_iterator(kNetnsDir, ec)) v.push_back(e.path().filename().string());
  return v;
}

// ---- create / destroy ---------------------------------------------------------------------------

namespace {

void ip(const std::vector<std::string>& args) {
  std::vector<std::string> argv{"ip"};
  argv.insert(argv.end(), args.begin(), args.end());
  check_tool(argv);
}

void in_ns(const std::string& ns, const std::vector<std::string>& args) {
  std::vector<std::string> argv{"ip", "netns", "exec", ns};
  argv.insert(argv.end(), args.begin(), args.end());
  check_tool(argv);
}

void add_namespace(const std::string& ns) {
  ip({"netns", "add", ns});
  ip({"-n", ns, "link", "set", "lo", "up"});
  // Only our IPv4 traffic inside: no IPv6 link-local chatter (router solicitations, MLD).
  in_ns(ns, {"sysctl", "-q", "-w", "net.ipv6.conf.all.disable_ipv6=1"});
  in_ns(ns, {"sysctl", "-q", "-w", "net.ipv6.conf.default.disable_ipv6=1"});
}

}  // namespace

void create_netns(const NetnsPlan& plan) {
  if (::geteuid() != 0)
    throw HostsError("namespace hosts need root (CAP_NET_ADMIN and CAP_SYS_ADMIN): run as root");
  const auto existing = list_namespaces();
  for (const auto& ns : plan.namespaces())
    for (const auto& e : existing)
      if (e == ns) throw HostsError("namespace " + ns + " exists already (another deployment of owner " +
                                    std::to_string(plan.owner) + "?)");
  try {
    add_namespace(plan.switch_ns);
    ip({"-n", plan.switch_ns, "link", "add", kBridge, "type", "bridge"});
    ip({"-n", plan.switch_ns, "link", "set", kBridge, "up"});
    for (const auto& h : plan.hosts) {
      add_namespace(h.ns);
      // Both ends made in place: the pair never exists in the root namespace.
      ip({"-n", h.ns, "link", "add", h.interface, "type", "veth", "peer", "name", h.port, "netns",
          plan.switch_ns});
      ip({"-n", plan.switch_ns, "link", "set", h.port, "master", kBridge});
      ip({"-n", plan.switch_ns, "link", "set", h.port, "up"});
      ip({"-n", h.ns, "addr", "add", h.address + "/" + std::to_string(h.prefix_len), "dev", h.interface});
      ip({"-n", h.ns, "link", "set", h.interface, "up"});
    }
    // Permanent neighbour entries: no ARP between the hosts at all. A first burst of frames would
    // otherwise wait for ARP in the kernel's small unresolved queue (seen here: the first ~250
    // frames of a burst lost under load), and a partition would leave entries to re-probe.
    std::vector<std::string> macs;
    for (const auto& h : plan.hosts) {
      const std::string out = check_tool({"ip", "-n", h.ns, "-o", "link", "show", h.interface});
      const auto at = out.find("link/ether ");
      if (at == std::string::npos) throw HostsError("no MAC address on " + h.ns + " " + h.interface + ": " + out);
      macs.push_back(out.substr(at + 11, 17));
    }
    // And the switch knows every port's MAC (static entries): without ARP it would never learn
    // them, and would flood every frame to every port.
    for (std::size_t j = 0; j < plan.hosts.size(); ++j)
      check_tool({"bridge", "-n", plan.switch_ns, "fdb", "replace", macs[j], "dev", plan.hosts[j].port, "master",
                  "static"});
    for (const auto& h : plan.hosts)
      for (std::size_t j = 0; j < plan.hosts.size(); ++j)
        if (plan.hosts[j].ns != h.ns)
          ip({"-n", h.ns, "neigh", "replace", plan.hosts[j].address, "lladdr", macs[j], "dev", h.interface,
              "nud", "permanent"});
  } catch (...) {
    destroy_netns(plan);
    throw;
  }
}

std::vector<std::string> destroy_netns(const NetnsPlan& plan, pid_t spare) {
  std::vector<std::string> problems;
  const auto existing = list_namespaces();
  const std::set<std::string> have(existing.begin(), existing.end());
  for (const auto& ns : plan.namespaces()) {
    if (!have.count(ns)) continue;
    // Processes still inside can only be this deployment's services (a SIGKILLed launcher's
    // children die by their parent-death signal, but a service started over ssh or by hand may
    // not): they would keep the namespace alive after its name is gone.
    try {
      const ToolResult r = run_tool({"ip", "netns", "pids", ns});
      std::istringstream pids(r.out);
      pid_t pid = 0;
      bool any = false;
      while (pids >> pid)
        if (pid > 0 && pid != ::getpid() && pid != spare) any = ::kill(pid, SIGKILL) == 0 || any;
      if (any) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      check_tool({"ip", "netns", "del", ns});
    } catch (const std::exception& e) {
      problems.push_back(e.what());
    }
  }
  return problems;
}

// ---- left-overs -----------------------------------------------------------------------------------

std::vector<Leftover> find_leftovers() {
  std::map<pid_t, Leftover> by_owner;
  for (const auto& s : read_states()) {
    if (s.alive()) continue;
    Leftover& l = by_owner[s.owner];
    l.owner = s.owner;
    l.has_state = true;
    l.why = "owner " + std::to_string(s.owner) + " and guardian " + std::to_string(s.guardian) +
            " are gone (deployment of " + s.hosts_file + ", made " + s.created + ")";
  }
  std::set<pid_t> live_with_state;
  for (const auto& s : read_states())
    if (s.alive()) live_with_state.insert(s.owner);
  for (const auto& ns : list_namespaces()) {
    const auto owner = owner_of_namespace(ns);
    if (!owner || live_with_state.count(*owner)) continue;
    if (!by_owner.count(*owner)) {
      // No state file: the owner died while making it, or the state was removed by hand. A live
      // process of that PID may be making it right now: only a dead owner's namespaces go.
      if (process_start_time(*owner)) continue;
      Leftover& l = by_owner[*owner];
      l.owner = *owner;
      l.why = "owner " + std::to_string(*owner) + " is gone (no state file)";
    }
    by_owner[*owner].namespaces.push_back(ns);
  }
  std::vector<Leftover> v;
  for (auto& [_, l] : by_owner) v.push_back(std::move(l));
  return v;
}

std::vector<std::string> clean_leftovers(const std::vector<Leftover>& leftovers) {
  std::vector<std::string> lines;
  for (const auto& l : leftovers) {
    NetnsPlan p;
    p.owner = l.owner;
    p.switch_ns = "";
    // Hosts first, the switch last (as destroy_netns orders them).
    for (const auto& ns : l.namespaces)
      if (ns.size() < 7 || ns.substr(ns.size() - 7) != "-switch") p.hosts.push_back({"", ns, "", "", "", 0});
    for (const auto& ns : l.namespaces)
      if (ns.size() >= 7 && ns.substr(ns.size() - 7) == "-switch") p.switch_ns = ns;
    const auto problems = destroy_netns(p);
    for (const auto& pr : problems) lines.push_back("left-over of " + std::to_string(l.owner) + ": " + pr);
    const auto now = list_namespaces();
    for (const auto& ns : l.namespaces) {
      const bool gone = std::find(now.begin(), now.end(), ns) == now.end();
      lines.push_back((gone ? "removed left-over namespace " : "could not remove left-over namespace ") +
                      ns + " (" + l.why + ")");
    }
    std::error_code ec;
    fs::remove_all(state_dir() / std::to_string(l.owner), ec);
    if (l.has_state) {
      fs::remove(state_file(l.owner), ec);
      lines.push_back("removed left-over state " + state_file(l.owner).string() + " (" + l.why + ")");
    }
  }
  return lines;
}

void enter_namespace(const std::string& ns) {
  const std::string path = std::string(kNetnsDir) + "/" + ns;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw HostsError("cannot open namespace " + path + ": " + std::strerror(errno));
  const int rc = ::setns(fd, CLONE_NEWNET);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw HostsError("setns(" + ns + "): " + std::strerror(err));
}

}  // namespace dcalnet::hosts
