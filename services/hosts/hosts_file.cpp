// Strict hosts-file loader: unknown keys, duplicates, wrong types and bad values are errors naming
// file, line, dotted key and value.
#include "hosts/hosts_file.hpp"

#include <arpa/inet.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

namespace dcalnet::hosts {

namespace fs = std::filesystem;

namespace {

std::string node_text(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const YAML::Node& n, const std::string& why) const {
    std::string where = file_;
    if (n.IsDefined() && !n.Mark().is_null()) where += ":" + std::to_string(n.Mark().line + 1);
    throw HostsError(where + ": " + (key.empty() ? "(document)" : key) + " = '" + node_text(n) +
                     "': " + why);
  }

  /// A required key that is absent: the line is the map's that should hold it.
  [[noreturn]] void missing(const std::string& key, const YAML::Node& parent, const std::string& why) const {
    std::string where = file_;
    if (parent.IsDefined() && !parent.Mark().is_null()) where += ":" + std::to_string(parent.Mark().line + 1);
    throw HostsError(where + ": " + key + " = 'null': " + why);
  }

  void check_map(const YAML::Node& n, const std::string& path,
                 const std::vector<std::string_view>& allowed) const {
    if (!n.IsMap()) fail(path, n, "expected a map");
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) fail(path, it->first, "keys must be plain names");
      const std::string k = it->first.Scalar();
      const std::string dotted = path.empty() ? k : path + "." + k;
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string list;
        for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(dotted, it->second, "unknown key (allowed here: " + list + ")");
      }
      if (!seen.insert(k).second) fail(dotted, it->second, "key given twice");
    }
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a string");
    return n.Scalar();
  }

  std::vector<std::string> text_list(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(key, n, "expected a list");
    std::vector<std::string> v;
    for (std::size_t i = 0; i < n.size(); ++i)
      v.push_back(text(n[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }

 private:
  std::string file_;
};

bool valid_host_name(const std::string& s) {
  if (s.empty() || s.size() > 13 || !(s[0] >= 'a' && s[0] <= 'z')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-'; });
}

bool parse_ipv4(const std::string& s, std::uint32_t& out) {
  in_addr a{};
  if (inet_pton(AF_INET, s.c_str(), &a) != 1) return false;
  out = ntohl(a.s_addr);
  return true;
}

std::string format_ipv4(std::uint32_t v) {
  in_addr a{};
  a.s_addr = htonl(v);
  char buf[INET_ADDRSTRLEN];
  return inet_ntop(AF_INET, &a, buf, sizeof buf) ? std::string(buf) : std::string();
}

/// A relative path that cannot climb out of the remote home ("" allowed).
bool safe_relative(const std::string& p) {
  if (p.empty()) return true;
  if (p.front() == '/' || p.front() == '~') return false;
  for (const auto& part : fs::path(p))
    if (part == "..") return false;
  return p.find_first_of("'\"`$\\ \t\n;&|<>*?") == std::string::npos;
}

bool safe_ssh_target(const std::string& s) {
  if (s.empty() || s.front() == '-') return false;  // never an ssh option
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '@' || c == '.' || c == '-' ||
           c == '_' || c == ':';
  });
}

}  // namespace

std::string_view to_string(HostsKind k) { return k == HostsKind::Netns ? "netns" : "ssh"; }

bool Host::runs(std::string_view service) const {
  return std::find(services.begin(), services.end(), service) != services.end();
}

const Host* HostsFile::find(std::string_view host) const {
  for (const auto& h : hosts)
    if (h.name == host) return &h;
  return nullptr;
}

const Host* HostsFile::host_of(std::string_view service) const {
  for (const auto& h : hosts)
    if (h.runs(service)) return &h;
  return nullptr;
}

bool is_private_ipv4(const std::string& a) {
  std::uint32_t v = 0;
  if (!parse_ipv4(a, v)) return false;
  return (v >> 24) == 10 || (v >> 20) == ((172u << 4) | 1u) || (v >> 16) == ((192u << 8) | 168u);
}

HostsFile parse_hosts(const std::string& yaml_text, const fs::path& label) {
  const std::string file = label.string();
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw HostsError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  const Reader r(file);
  r.check_map(root, "", {"kind", "network", "hosts"});
  HostsFile h;
  std::error_code ec;
  h.source = fs::absolute(label, ec).lexically_normal();
  if (ec) h.source = label;
  h.name = label.stem().string();

  if (!root["kind"]) r.missing("kind", root, "required: netns or ssh");
  const std::string kind = r.text(root["kind"], "kind");
  if (kind == "netns") h.kind = HostsKind::Netns;
  else if (kind == "ssh") h.kind = HostsKind::Ssh;
  else r.fail("kind", root["kind"], "must be netns or ssh");

  std::uint32_t base = 0;
  if (h.kind == HostsKind::Netns) {
    const YAML::Node net = root["network"];
    if (!net) r.missing("network", root, "required for kind netns: {subnet: 10.77.0.0/24}");
    r.check_map(net, "network", {"subnet"});
    if (!net["subnet"]) r.missing("network.subnet", net, "required, e.g. 10.77.0.0/24");
    const std::string cidr = r.text(net["subnet"], "network.subnet");
    const auto slash = cidr.find('/');
    int len = -1;
    if (slash != std::string::npos) {
      try {
        std::size_t used = 0;
        len = std::stoi(cidr.substr(slash + 1), &used);
        if (used != cidr.size() - slash - 1) len = -1;
      } catch (const std::exception&) {
        len = -1;
      }
    }
    if (slash == std::string::npos || len < 8 || len > 30 || !parse_ipv4(cidr.substr(0, slash), base))
      r.fail("network.subnet", net["subnet"], "expected an IPv4 network a.b.c.d/len with len in [8, 30]");
    const std::uint32_t mask = len == 0 ? 0 : ~std::uint32_t{0} << (32 - len);
    if ((base & ~mask) != 0)
      r.fail("network.subnet", net["subnet"], "has host bits set: the network address is " +
                                                  format_ipv4(base & mask) + "/" + std::to_string(len));
    // Private only: these addresses exist inside namespaces of this machine and must never look
    // like (or be routed as) someone else's public address.
    if (!is_private_ipv4(format_ipv4(base)) || !is_private_ipv4(format_ipv4(base | ~mask)))
      r.fail("network.subnet", net["subnet"],
             "must be private (inside 10.0.0.0/8, 172.16.0.0/12 or 192.168.0.0/16)");
    h.subnet = format_ipv4(base);
    h.prefix_len = len;
  } else if (root["network"]) {
    r.fail("network", root["network"], "only for kind netns (ssh hosts give their own address)");
  }

  const YAML::Node hosts = root["hosts"];
  if (!hosts) r.missing("hosts", root, "required: a map of host name to host");
  r.check_map(hosts, "hosts", {});
  if (hosts.size() == 0) r.fail("hosts", hosts, "must name at least one host");
  std::set<std::string> placed;
  for (auto it = hosts.begin(); it != hosts.end(); ++it) {
    Host host;
    host.name = it->first.Scalar();
    const std::string key = "hosts." + host.name;
    const YAML::Node n = it->second;
    if (!valid_host_name(host.name))
      r.fail(key, it->first, "host names are 1..13 characters a-z, 0-9, '-', starting with a letter");
    if (h.kind == HostsKind::Netns) {
      r.check_map(n, key, {"services"});
    } else {
      r.check_map(n, key, {"services", "ssh", "address", "interface", "bin_dir", "work_dir"});
    }
    if (!n["services"]) r.missing(key + ".services", n, "required (may be [])");
    host.services = r.text_list(n["services"], key + ".services");
    for (std::size_t i = 0; i < host.services.size(); ++i) {
      const auto& s = host.services[i];
      const std::string sk = key + ".services[" + std::to_string(i) + "]";
      if (std::find(std::begin(kPlaceable), std::end(kPlaceable), s) == std::end(kPlaceable))
        r.fail(sk, n["services"][i],
               "unknown service (planner, controller, plant, monitor, telemetry, launcher)");
      if (!placed.insert(s).second)
        r.fail(sk, n["services"][i], "placed twice (a service runs on exactly one host)");
    }
    if (h.kind == HostsKind::Netns) {
      const std::uint32_t index = static_cast<std::uint32_t>(h.hosts.size()) + 1;
      const std::uint32_t size = std::uint32_t{1} << (32 - h.prefix_len);
      if (index >= size - 1)
        r.fail("network.subnet", root["network"]["subnet"],
               "too small for " + std::to_string(hosts.size()) + " hosts");
      host.address = format_ipv4(base + index);
      host.interface = kNetnsInterface;
    } else {
      const bool is_launcher = host.runs("launcher");
      for (const char* k : {"address", "interface"})
        if (!n[k]) r.missing(key + "." + k, n, "required for ssh deployments (the DDS network)");
      host.address = r.text(n["address"], key + ".address");
      std::uint32_t ignored = 0;
      if (!parse_ipv4(host.address, ignored))
        r.fail(key + ".address", n["address"], "expected an IPv4 address");
      host.interface = r.text(n["interface"], key + ".interface");
      if (host.interface.empty() || host.interface.size() > 15 ||
          host.interface.find_first_of("/ \t'\"") != std::string::npos)
        r.fail(key + ".interface", n["interface"], "expected a network interface name");
      if (n["ssh"]) {
        if (is_launcher)
          r.fail(key + ".ssh", n["ssh"], "the launcher's host is this machine: no ssh target");
        host.ssh = r.text(n["ssh"], key + ".ssh");
        if (!safe_ssh_target(host.ssh))
          r.fail(key + ".ssh", n["ssh"], "expected user@host (letters, digits, . - _ @ :)");
      } else if (!is_launcher) {
        r.missing(key + ".ssh", n, "required: user@host (only the launcher's host has none)");
      }
      for (auto [k, dst] : {std::pair{"bin_dir", &host.bin_dir}, std::pair{"work_dir", &host.work_dir}}) {
        if (!n[k]) continue;
        if (is_launcher) r.fail(key + "." + k, n[k], "only for remote hosts (ssh)");
        *dst = r.text(n[k], key + "." + k);
        // Remote paths are relative to the remote user's home: never a path of this machine.
        if (!safe_relative(*dst))
          r.fail(key + "." + k, n[k],
                 "must be relative to the remote home (no leading '/', '~' or '..', no spaces or "
                 "shell characters)");
      }
      if (!host.ssh.empty() && host.work_dir.empty()) host.work_dir = "dcalnet-runs";
    }
    h.hosts.push_back(std::move(host));
  }
  if (!placed.count("launcher"))
    r.fail("hosts", hosts, "no host runs the launcher: add 'launcher' to one host's services");
  if (h.kind == HostsKind::Ssh) {
    std::set<std::string> addrs;
    for (const auto& host : h.hosts)
      if (!addrs.insert(host.address).second)
        r.fail("hosts." + host.name + ".address", hosts[host.name]["address"], "used by two hosts");
  }
  return h;
}

HostsFile load_hosts(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw HostsError(file.string() + ": cannot read the hosts file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_hosts(ss.str(), file);
}

void check_placement(const HostsFile& h, const std::vector<std::string>& enabled_services) {
  for (const auto& s : enabled_services)
    if (!h.host_of(s))
      throw HostsError(h.source.string() + ": service '" + s +
                       "' of the experiment is placed on no host (add it to one host's services)");
}

}  // namespace dcalnet::hosts
