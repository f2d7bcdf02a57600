#pragma once
// Faults on the wire between namespace hosts, with nftables in the switch namespace.
//
// Every frame between two hosts crosses the switch's bridge, so one `bridge` table there sees all
// of them: the sender's sendmsg() succeeds and the frame is lost "on the cable", which is what a
// DDS implementation can repair (a drop in the sender's own output hook would fail the send, and
// the vendor would retry it). There is no netem in this kernel: delay stays in the project's
// emulator (linkemu).
//
//   table bridge dcalnet
//     chain account_in  (forward, priority -10): per port, UDP frames the host sent
//     chain faults      (forward, priority 0):   one `jump f<id>` per active fault
//     chain account_out (forward, priority 10):  per port, UDP frames delivered to the host
//     chain f<id>:   "seen" counter rule(s), then the drop rule(s) with their counters
//
// Kinds (per host, or per link between two hosts; each direction or one):
//   loss       random loss of UDP frames at `rate` (numgen random: independent per frame)
//   burst      `burst` consecutive UDP frames out of every `every` (numgen inc: bursts of exactly
//              that length, in frame counts; nftables keeps no Markov state, so no Gilbert–Elliott)
//   partition  every IPv4 frame, for as long as the fault is active (the hosts use no ARP:
//              permanent neighbour entries, so the outage ends exactly with the fault)
// The counters are read back at any time and kept after the fault is removed.
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hosts/netns.hpp"

namespace dcalnet::hosts {

struct WireFault {
  enum class Kind { Loss, Burst, Partition };
  enum class Direction { Both, Out, In };  ///< relative to `host`: out = frames it sends
  Kind kind = Kind::Loss;
  std::string host;          ///< the host it acts at
  std::string peer;          ///< "" = every other host; else only the link host <-> peer
  Direction direction = Direction::Both;
  double rate = 0.0;         ///< Loss: probability per frame, (0, 1]
  std::uint32_t burst = 0;   ///< Burst: frames dropped in a row …
  std::uint32_t every = 0;   ///< … out of every this many (burst < every)

  std::string describe() const;  ///< "loss 5% at plant-host (both ways)"
};

struct WireCounters {
  std::uint64_t seen = 0;     ///< frames the fault's rules looked at
  std::uint64_t dropped = 0;  ///< frames it dropped
  double fraction() const { return seen ? static_cast<double>(dropped) / static_cast<double>(seen) : 0.0; }
};

struct PortCounters {
  std::uint64_t in_frames = 0, in_bytes = 0;    ///< UDP frames the host sent (before any fault)
  std::uint64_t out_frames = 0, out_bytes = 0;  ///< UDP frames delivered to the host (after them)
};

/// A flow of UDP frames between two hosts counted as it enters and as it leaves the switch (the
/// difference is what the faults dropped). `dport_lo..dport_hi` selects DDS ports (RTPS port
/// mapping: user unicast traffic of domain d, participant p, goes to 7411 + 250·d + 2·p);
/// `min_udp_len` (UDP header included) separates data frames from heartbeats and acknowledgements.
/// `dports`, when not empty, replaces the range: exactly those ports (the user ports of every
/// participant index of a host, 7411 + 250·d + 2·p, without the metatraffic ports between them).
struct FlowSpec {
  std::string name;
  std::string from, to;
  std::uint16_t dport_lo = 0, dport_hi = 65535;
  std::uint32_t min_udp_len = 0;
  std::vector<std::uint16_t> dports;
};
struct FlowCounters {
  std::uint64_t sent = 0;       ///< frames that entered the switch
  std::uint64_t delivered = 0;  ///< frames that left it
  std::uint64_t dropped() const { return sent > delivered ? sent - delivered : 0; }
};

class WireFaults {
 public:
  /// Installs the table in the plan's switch namespace (replacing one left by an earlier run).
  explicit WireFaults(NetnsPlan plan);
  /// Removes the table (counters are lost: read them first).
  ~WireFaults();
  WireFaults(const WireFaults&) = delete;
  WireFaults& operator=(const WireFaults&) = delete;

  /// Validates (HostsError naming the field) and installs; returns the fault's id.
  int add(const WireFault& f);
  /// Removes an active fault; its final counters stay readable. Unknown ids are an error.
  WireCounters remove(int id);
  /// Current (active) or final (removed) counters of a fault.
  WireCounters counters(int id);
  /// Counters of every port (UDP only), read now.
  std::map<std::string, PortCounters> ports();
  /// Counts a flow from now on (HostsError on an unknown host or a name used twice).
  void add_flow(const FlowSpec& f);
  /// Every flow's counters, read now.
  std::map<std::string, FlowCounters> flows();
  bool active(int id) const { return active_.count(id) != 0; }

 private:
  std::string nft(const std::string& script, bool json_out = false);
  const NetnsHost& host(const std::string& name, const std::string& field) const;
  WireCounters read_chain(int id);

  NetnsPlan plan_;
  int next_id_ = 1;
  std::map<int, WireFault> active_;
  std::map<int, WireCounters> final_;
  std::map<std::string, FlowSpec> flows_;
};

/// Frames of at least this UDP length (header included) are data frames: a DDS sample of the
/// loop's topics is >= 140 bytes on the wire on both vendors; a HEARTBEAT, ACKNACK or GAP without
/// data <= 100 (RTPS header 20, INFO_DST 16, one submessage <= 60, UDP 8).
inline constexpr std::uint32_t kMinDataUdpLen = 120;

/// The name of the flow counted from host `from` to host `to` on a domain ("control" or
/// "telemetry"): every data frame (>= kMinDataUdpLen) to the user ports of `to`'s participants.
std::string data_flow_name(const std::string& domain_role, const std::string& from, const std::string& to);

/// launcher.json hosts.wire.reliable: per reliable control-domain topic whose writer and reader
/// are on different hosts, {topic, writer, reader, from, to, flow, wire_sent, wire_dropped (data
/// frames, nftables), written and app_lost (the reader's link statistics in network.json:
/// delivered + lost, lost), repairs (wire_sent − written, 0 if below)}; null where a figure is
/// missing. `flows` is hosts.wire.flows, `placement` service → host.
nlohmann::json reliable_wire_report(const nlohmann::json& flows, const nlohmann::json& network,
                                    const std::map<std::string, std::string>& placement);

}  // namespace dcalnet::hosts
