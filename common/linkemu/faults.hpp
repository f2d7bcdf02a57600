#pragma once
// An experiment's fault schedule (`faults:`), and how its network faults act in lockstep.
//
//   faults:
//     - {at: 5.0, duration: 1.0, kind: partition, target: plant}       # the plant's host cut off
//     - {at: 2.0, duration: 20.0, kind: loss, target: plant, rate: 0.05}
//     - {at: 3.0, duration: 2.0, kind: burst, target: plant, burst: 10, every: 100}
//     - {at: 3.0, duration: 2.0, kind: loss, target: plant, peer: controller, direction: out, rate: 0.2}
//     - {at: 4.0, kind: kill, target: controller}                       # SIGKILL
//     - {at: 4.0, duration: 1.0, kind: hang, target: controller}        # SIGSTOP … SIGCONT
//     - {at: 6.0, kind: restart, target: planner}                       # SIGKILL, started again
//
// `at` is plant time [s]. Network kinds (loss, burst, partition) act at the *host* of `target`
// (a service name, or host:<name> of the hosts file), on its link to `peer`'s host if given
// (else to every host), in `direction` (both | out = what the host sends | in = what it receives).
// Process kinds (kill, hang, restart) act on the service `target`.
//
// Where they act:
//  - realtime on namespace hosts: on the wire, with nftables (services/hosts/wire_faults.hpp),
//    begun and ended by the launcher at the plant time it observes;
//  - lockstep: through the link emulator, on the steps inside the window [at, at + duration):
//    deterministic, the same on every vendor and every re-run (lockstep_windows() below). Only the
//    two emulated links (state: plant → controller, command: controller → plant) exist there.
// A path between two services on one host does not cross the wire: no network fault touches it
// (the same in both modes). Without a hosts file every service counts as a host of its own.
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dcalnet::linkemu {

struct FaultSpec {
  enum class Kind { Loss, Burst, Partition, Kill, Hang, Restart };
  enum class Direction { Both, Out, In };
  double at = 0.0;           ///< plant time [s], >= 0
  double duration = 0.0;     ///< [s]; network kinds and hang: > 0; kill and restart: 0
  Kind kind = Kind::Loss;
  std::string target;        ///< service, or "host:<name>"
  std::string peer;          ///< "" = every other host; service or "host:<name>"
  Direction direction = Direction::Both;
  double rate = 0.0;         ///< loss: (0, 1]
  std::uint32_t burst = 0;   ///< burst: consecutive samples (frames on the wire) dropped …
  std::uint32_t every = 0;   ///< … out of every this many, 1 <= burst < every

  bool network() const { return kind == Kind::Loss || kind == Kind::Burst || kind == Kind::Partition; }
  double end() const { return at + duration; }
  std::string describe() const;  ///< "partition at plant for 1 s from t = 5 s"
};

std::string_view to_string(FaultSpec::Kind k);  ///< loss | burst | partition | kill | hang | restart
std::optional<FaultSpec::Kind> fault_kind_from_string(std::string_view s);
std::string_view to_string(FaultSpec::Direction d);  ///< both | out | in
std::optional<FaultSpec::Direction> fault_direction_from_string(std::string_view s);

/// A bad fault: what() reads "faults[i].key = 'value': reason".
class FaultError : public std::runtime_error {
 public:
  FaultError(std::size_t index, const std::string& key, const std::string& value, const std::string& why);
  std::size_t index() const { return index_; }
  const std::string& key() const { return key_; }

 private:
  std::size_t index_;
  std::string key_;
};

/// The placement the faults are read against: the host of a service ("" if not running), and
/// whether a host name exists (for "host:<name>" targets).
struct Placement {
  std::function<std::string(const std::string& service)> host_of;
  std::function<bool(const std::string& host)> host_exists;
};

/// Checks each fault on its own and against the placement: known kinds, targets that run, the
/// fields each kind needs and no others, a window inside [0, duration_s]. FaultError names it.
void validate_faults(const std::vector<FaultSpec>& faults, const Placement& where, double duration_s);

/// The host a fault's target (or peer) names: host:<name> → name, a service → its host.
std::string fault_host(const std::string& target_or_peer, const Placement& where);

/// Whether a network fault acts on the path from host `src` to host `dst` (src != dst).
bool fault_acts_on_path(const FaultSpec& f, const std::string& src, const std::string& dst,
                        const Placement& where);

/// A fault as the link emulator applies it: samples with seq in [first_seq, end_seq) are dropped
/// (all of them, at `rate` with an independent draw per seq, or `burst` of every `every` seqs
/// counted from first_seq).
struct FaultWindow {
  enum class Effect { Drop, Loss, Burst };
  std::uint64_t first_seq = 0, end_seq = 0;
  Effect effect = Effect::Drop;
  double rate = 0.0;
  std::uint32_t burst = 0, every = 0;
  std::size_t fault_index = 0;  ///< position in the schedule
};

/// The windows of `faults` on the path src → dst, in steps of `step_s` (seq k = the sample of
/// step k, at plant time k·step_s: the window holds the steps with at <= k·step_s < at + duration).
std::vector<FaultWindow> lockstep_windows(const std::vector<FaultSpec>& faults, const std::string& src,
                                          const std::string& dst, const Placement& where, double step_s);

}  // namespace dcalnet::linkemu
