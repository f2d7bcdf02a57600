#include "hosts/wire_faults.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "hosts/tool.hpp"

namespace dcalnet::hosts {

using json = nlohmann::json;

namespace {
constexpr const char* kTable = "bridge dcalnet";
/// numgen random draws in [0, kRateScale): a rate is resolved to 1e-6.
constexpr std::uint32_t kRateScale = 1000000;

std::string q(const std::string& s) { return "\"" + s + "\""; }

/// A string field of a rule ("" if none). (json::value(key, "") trips GCC 12's -Wnull-dereference.)
std::string str_of(const json& rule, const char* key) {
  const auto it = rule.find(key);
  return it != rule.end() && it->is_string() ? it->get<std::string>() : std::string();
}
std::string comment_of(const json& rule) { return str_of(rule, "comment"); }

const char* dir_text(WireFault::Direction d) {
  switch (d) {
    case WireFault::Direction::Both: return "both ways";
    case WireFault::Direction::Out: return "frames it sends";
    case WireFault::Direction::In: return "frames it receives";
  }
  return "?";
}
}  // namespace

std::string WireFault::describe() const {
  char head[96];
  switch (kind) {
    case Kind::Loss: std::snprintf(head, sizeof head, "loss %.4g%%", 100.0 * rate); break;
    case Kind::Burst: std::snprintf(head, sizeof head, "burst loss %u of every %u frames", burst, every); break;
    case Kind::Partition: std::snprintf(head, sizeof head, "partition"); break;
  }
  return std::string(head) + " at " + host + (peer.empty() ? "" : " on its link to " + peer) + " (" +
         dir_text(direction) + ")";
}

WireFaults::WireFaults(NetnsPlan plan) : plan_(std::move(plan)) {
  // Frames a host sends are counted before any fault (priority -10), frames it receives after
  // them (+10): "in" is what it put on the wire, "out" what the wire delivered to it.
  std::string s = "add table " + std::string(kTable) + "\ndelete table " + kTable + "\n";
  s += "table " + std::string(kTable) + " {\n";
  s += "  chain account_in {\n    type filter hook forward priority -10; policy accept;\n";
  for (const auto& h : plan_.hosts)
    s += "    iifname " + q(h.port) + " meta l4proto udp counter comment " + q("in " + h.host) + "\n";
  s += "  }\n  chain faults {\n    type filter hook forward priority 0; policy accept;\n  }\n";
  s += "  chain account_out {\n    type filter hook forward priority 10; policy accept;\n";
  for (const auto& h : plan_.hosts)
    s += "    oifname " + q(h.port) + " meta l4proto udp counter comment " + q("out " + h.host) + "\n";
  s += "  }\n}\n";
  nft(s);
}

WireFaults::~WireFaults() {
  try {
    run_tool({"ip", "netns", "exec", plan_.switch_ns, "nft", "delete", "table", "bridge", "dcalnet"});
  } catch (const std::exception&) {
    // The switch namespace may be gone already: then so is the table.
  }
}

std::string WireFaults::nft(const std::string& script, bool json_out) {
  std::vector<std::string> argv{"ip", "netns", "exec", plan_.switch_ns, "nft"};
  if (json_out) argv.push_back("-j");
  argv.insert(argv.end(), {"-f", "-"});
  return check_tool(argv, script);
}

const NetnsHost& WireFaults::host(const std::string& name, const std::string& field) const {
  const NetnsHost* h = plan_.find(name);
  if (!h) {
    std::string names;
    for (const auto& x : plan_.hosts) names += (names.empty() ? "" : ", ") + x.host;
    throw HostsError("wire fault: " + field + " = '" + name + "': no such host (hosts: " + names + ")");
  }
  return *h;
}

int WireFaults::add(const WireFault& f) {
  const NetnsHost& h = host(f.host, "host");
  const NetnsHost* p = f.peer.empty() ? nullptr : &host(f.peer, "peer");
  if (p && p->host == h.host) throw HostsError("wire fault: peer = '" + f.peer + "': the same host as host");
  std::string verdict;
  switch (f.kind) {
    case WireFault::Kind::Loss: {
      if (!(f.rate > 0.0 && f.rate <= 1.0))
        throw HostsError("wire fault: rate = '" + std::to_string(f.rate) + "': must be in (0, 1]");
      const auto n = static_cast<std::uint32_t>(std::llround(f.rate * kRateScale));
      if (n < kRateScale)  // numgen's range is [0, mod): rate 1 is an unconditional drop
        verdict = "numgen random mod " + std::to_string(kRateScale) + " < " +
                  std::to_string(std::max<std::uint32_t>(n, 1));
      break;
    }
    case WireFault::Kind::Burst:
      if (f.burst < 1 || f.every <= f.burst)
        throw HostsError("wire fault: burst = " + std::to_string(f.burst) + ", every = " +
                         std::to_string(f.every) + ": need 1 <= burst < every");
      verdict = "numgen inc mod " + std::to_string(f.every) + " < " + std::to_string(f.burst);
      break;
    case WireFault::Kind::Partition: break;
  }
  // Loss acts on UDP (all of DDS); a partition on all of IPv4 (the hosts need no ARP: their
  // neighbour entries are permanent, netns.hpp).
  const std::string udp = f.kind == WireFault::Kind::Partition ? " ether type ip" : " meta l4proto udp";
  // The matches: frames leaving the host (iif = its port) and/or reaching it (oif = its port).
  std::vector<std::string> matches;
  const std::string from_h = "iifname " + q(h.port) + (p ? " oifname " + q(p->port) : "");
  const std::string to_h = "oifname " + q(h.port) + (p ? " iifname " + q(p->port) : "");
  if (f.direction != WireFault::Direction::In) matches.push_back(from_h);
  if (f.direction != WireFault::Direction::Out) matches.push_back(to_h);

  const int id = next_id_++;
  const std::string chain = "f" + std::to_string(id);
  std::string s = "add chain " + std::string(kTable) + " " + chain + "\n";
  for (const auto& m : matches) {
    s += "add rule " + std::string(kTable) + " " + chain + " " + m + udp + " counter comment \"seen\"\n";
    s += "add rule " + std::string(kTable) + " " + chain + " " + m +
         (verdict.empty() ? std::string() : " " + verdict) + " counter drop comment \"drop\"\n";
  }
  s += "add rule " + std::string(kTable) + " faults jump " + chain + " comment " + q(chain) + "\n";
  nft(s);
  active_[id] = f;
  return id;
}

WireCounters WireFaults::read_chain(int id) {
  const std::string out = check_tool({"ip", "netns", "exec", plan_.switch_ns, "nft", "-j", "list", "chain",
                                      "bridge", "dcalnet", "f" + std::to_string(id)});
  const json j = json::parse(out, nullptr, false);
  if (j.is_discarded()) throw HostsError("nft -j list chain: unreadable output: " + out.substr(0, 200));
  WireCounters c;
  for (const auto& item : j.at("nftables")) {
    if (!item.contains("rule")) continue;
    const auto& r = item["rule"];
    std::uint64_t packets = 0;
    for (const auto& e : r.at("expr"))
      if (e.contains("counter")) packets += e["counter"].at("packets").get<std::uint64_t>();
    const std::string comment = comment_of(r);
    if (comment == "seen") c.seen += packets;
    else if (comment == "drop") c.dropped += packets;
  }
  return c;
}

WireCounters WireFaults::counters(int id) {
  if (auto it = final_.find(id); it != final_.end()) return it->second;
  if (!active_.count(id)) throw HostsError("wire fault " + std::to_string(id) + ": no such fault");
  return read_chain(id);
}

WireCounters WireFaults::remove(int id) {
  if (!active_.count(id)) throw HostsError("wire fault " + std::to_string(id) + ": not active");
  const std::string chain = "f" + std::to_string(id);
  // Unhook first so that no frame is counted after the final read.
  const std::string list = check_tool({"ip", "netns", "exec", plan_.switch_ns, "nft", "-j", "-a", "list",
                                       "chain", "bridge", "dcalnet", "faults"});
  const json j = json::parse(list, nullptr, false);
  std::string s;
  if (!j.is_discarded())
    for (const auto& item : j.at("nftables"))
      if (item.contains("rule") && comment_of(item["rule"]) == chain)
        s += "delete rule " + std::string(kTable) + " faults handle " +
             std::to_string(item["rule"].at("handle").get<std::uint64_t>()) + "\n";
  if (s.empty()) throw HostsError("wire fault " + std::to_string(id) + ": its jump rule is gone");
  nft(s);
  const WireCounters c = read_chain(id);
  nft("flush chain " + std::string(kTable) + " " + chain + "\ndelete chain " + kTable + " " + chain + "\n");
  active_.erase(id);
  final_[id] = c;
  return c;
}

void WireFaults::add_flow(const FlowSpec& f) {
  const NetnsHost& a = host(f.from, "flow.from");
  const NetnsHost& b = host(f.to, "flow.to");
  if (f.name.empty() || f.name.find_first_of("\" :") != std::string::npos)
    throw HostsError("wire flow: name = '" + f.name + "': a plain word");
  if (flows_.count(f.name)) throw HostsError("wire flow: name = '" + f.name + "': counted already");
  if (f.dports.empty() && f.dport_lo > f.dport_hi) throw HostsError("wire flow " + f.name + ": dport range is empty");
  std::string ports;
  for (const auto port : f.dports) ports += (ports.empty() ? "" : ", ") + std::to_string(port);
  std::string m = "iifname " + q(a.port) + " oifname " + q(b.port) + " udp dport " +
                  (f.dports.empty() ? std::to_string(f.dport_lo) + "-" + std::to_string(f.dport_hi) : "{ " + ports + " }");
  if (f.min_udp_len > 0) m += " udp length >= " + std::to_string(f.min_udp_len);
  nft("add rule " + std::string(kTable) + " account_in " + m + " counter comment " + q("flow:" + f.name + ":in") +
      "\nadd rule " + std::string(kTable) + " account_out " + m + " counter comment " + q("flow:" + f.name + ":out") +
      "\n");
  flows_[f.name] = f;
}

std::map<std::string, FlowCounters> WireFaults::flows() {
  std::map<std::string, FlowCounters> m;
  for (const auto& [name, _] : flows_) m[name] = {};
  if (flows_.empty()) return m;
  const std::string out =
      check_tool({"ip", "netns", "exec", plan_.switch_ns, "nft", "-j", "list", "table", "bridge", "dcalnet"});
  const json j = json::parse(out, nullptr, false);
  if (j.is_discarded()) throw HostsError("nft -j list table: unreadable output");
  for (const auto& item : j.at("nftables")) {
    if (!item.contains("rule")) continue;
    const std::string c = comment_of(item["rule"]);
    if (c.rfind("flow:", 0) != 0) continue;
    const auto colon = c.rfind(':');
    const std::string name = c.substr(5, colon - 5), dir = c.substr(colon + 1);
    for (const auto& e : item["rule"].at("expr"))
      if (e.contains("counter")) {
        const auto pk = e["counter"].at("packets").get<std::uint64_t>();
        (dir == "in" ? m[name].sent : m[name].delivered) += pk;
      }
  }
  return m;
}

std::map<std::string, PortCounters> WireFaults::ports() {
  const std::string out =
      check_tool({"ip", "netns", "exec", plan_.switch_ns, "nft", "-j", "list", "table", "bridge", "dcalnet"});
  const json j = json::parse(out, nullptr, false);
  std::map<std::string, PortCounters> m;
  if (j.is_discarded()) throw HostsError("nft -j list chain: unreadable output");
  for (const auto& item : j.at("nftables")) {
    if (!item.contains("rule")) continue;
    const auto& r = item["rule"];
    const std::string chain = str_of(r, "chain");
    if (chain != "account_in" && chain != "account_out") continue;
    const std::string comment = comment_of(r);
    if (comment.rfind("flow:", 0) == 0) continue;
    const auto sp = comment.find(' ');
    if (sp == std::string::npos) continue;
    for (const auto& e : r.at("expr")) {
      if (!e.contains("counter")) continue;
      auto& pc = m[comment.substr(sp + 1)];
      const auto pk = e["counter"].at("packets").get<std::uint64_t>();
      const auto by = e["counter"].at("bytes").get<std::uint64_t>();
      if (comment.rfind("in ", 0) == 0) pc.in_frames += pk, pc.in_bytes += by;
      else pc.out_frames += pk, pc.out_bytes += by;
    }
  }
  return m;
}

std::string data_flow_name(const std::string& domain_role, const std::string& from, const std::string& to) {
  return domain_role + "/" + from + ">" + to;
}

json reliable_wire_report(const json& flows, const json& network, const std::map<std::string, std::string>& placement) {
  struct Topic {
    const char* name;
    const char* writer;
    const char* reader;
    const char* link;  ///< network.json links.<link>: the reader's sequence-number accounting
  };
  // The reliable control-domain topics of the loop: each is the only data on its (writer host →
  // reader host) flow of the control domain (the rest there is acknowledgements and heartbeats,
  // below the data size; the table stays on control-host, experiment control comes from the
  // launcher's host). The telemetry-domain flows mix several topics: their frames are in `flows`.
  constexpr Topic kTopics[] = {{"dcalnet/joint_state", "plant", "controller", "state"},
                               {"dcalnet/torque_command", "controller", "plant", "command"}};
  json out = json::array();
  for (const auto& t : kTopics) {
    const auto w = placement.find(t.writer), r = placement.find(t.reader);
    if (w == placement.end() || r == placement.end() || w->second == r->second) continue;  // not on the wire
    json j = {{"topic", t.name}, {"writer", t.writer}, {"reader", t.reader}, {"from", w->second}, {"to", r->second}};
    const std::string flow = data_flow_name("control", w->second, r->second);
    const json* f = flows.is_object() && flows.contains(flow) ? &flows.at(flow) : nullptr;
    const json* l = network.is_object() && network.contains("links") && network["links"].is_object() &&
                            network["links"].contains(t.link) && network["links"][t.link].is_object()
                        ? &network["links"][t.link]
                        : nullptr;
    j["flow"] = flow;
    j["wire_sent"] = f ? f->value("sent", json(nullptr)) : json(nullptr);
    j["wire_dropped"] = f ? f->value("dropped", json(nullptr)) : json(nullptr);
    if (l && l->contains("delivered") && l->contains("lost")) {
      const auto delivered = (*l)["delivered"].get<std::uint64_t>(), lost = (*l)["lost"].get<std::uint64_t>();
      j["written"] = delivered + lost;  // every seq the reader accounts for: received or missing
      j["app_lost"] = lost;
    } else {
      j["written"] = j["app_lost"] = nullptr;
    }
    // Repairs: data frames on the flow beyond one per sample written (a vendor packing several
    // retransmissions into one frame makes this a lower bound).
    if (f && !j["written"].is_null()) {
      const auto sent = f->at("sent").get<std::uint64_t>(), written = j["written"].get<std::uint64_t>();
      j["repairs"] = sent > written ? sent - written : 0;
    } else {
      j["repairs"] = nullptr;
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace dcalnet::hosts
