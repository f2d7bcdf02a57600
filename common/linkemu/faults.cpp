#include "linkemu/faults.hpp"

#include <charconv>
#include <cmath>

namespace dcalnet::linkemu {

namespace {

std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

constexpr std::string_view kHostPrefix = "host:";

bool is_host_ref(const std::string& s) { return s.rfind(kHostPrefix, 0) == 0; }

/// The first step k with k·step >= t (1e-9 relative slack: 0.3 / 0.001 is 300, not 301).
std::uint64_t first_step_at_or_after(double t, double step) {
  const double x = t / step;
  const double k = std::ceil(x - 1e-9 * std::max(1.0, x));
  return k <= 0.0 ? 0 : static_cast<std::uint64_t>(k);
}

}  // namespace

std::string_view to_string(FaultSpec::Kind k) {
  switch (k) {
    case FaultSpec::Kind::Loss: return "loss";
    case FaultSpec::Kind::Burst: return "burst";
    case FaultSpec::Kind::Partition: return "partition";
    case FaultSpec::Kind::Kill: return "kill";
    case FaultSpec::Kind::Hang: return "hang";
    case FaultSpec::Kind::Restart: return "restart";
  }
  return "?";
}

std::optional<FaultSpec::Kind> fault_kind_from_string(std::string_view s) {
  for (auto k : {FaultSpec::Kind::Loss, FaultSpec::Kind::Burst, FaultSpec::Kind::Partition,
                 FaultSpec::Kind::Kill, FaultSpec::Kind::Hang, FaultSpec::Kind::Restart})
    if (to_string(k) == s) return k;
  return std::nullopt;
}

std::string_view to_string(FaultSpec::Direction d) {
  switch (d) {
    case FaultSpec::Direction::Both: return "both";
    case FaultSpec::Direction::Out: return "out";
    case FaultSpec::Direction::In: return "in";
  }
  return "?";
}

std::optional<FaultSpec::Direction> fault_direction_from_string(std::string_view s) {
  for (auto d : {FaultSpec::Direction::Both, FaultSpec::Direction::Out, FaultSpec::Direction::In})
    if (to_string(d) == s) return d;
  return std::nullopt;
}

std::string FaultSpec::describe() const {
  // Appends only: GCC 12 warns (-Wrestrict, a false positive) on "literal" + std::string&&.
  std::string s(to_string(kind));
  if (kind == Kind::Loss) s.append(" ").append(num(100.0 * rate)).append("%");
  if (kind == Kind::Burst) s.append(" ").append(std::to_string(burst)).append(" of every ").append(std::to_string(every));
  s.append(network() ? " at " : " of ").append(target);
  if (network() && !peer.empty()) s.append("<->").append(peer);
  if (network() && direction != Direction::Both) s.append(" (").append(to_string(direction)).append(")");
  s.append(" at t = ").append(num(at)).append(" s");
  if (duration > 0.0) s.append(" for ").append(num(duration)).append(" s");
  return s;
}

namespace {
std::string fault_message(std::size_t index, const std::string& key, const std::string& value,
                          const std::string& why) {
  std::string m("faults[");
  m.append(std::to_string(index)).append("].").append(key).append(" = '").append(value).append("': ").append(why);
  return m;
}
}  // namespace

FaultError::FaultError(std::size_t index, const std::string& key, const std::string& value,
                       const std::string& why)
    : std::runtime_error(fault_message(index, key, value, why)),
      index_(index),
      key_(key) {}

std::string fault_host(const std::string& t, const Placement& where) {
  if (is_host_ref(t)) return t.substr(kHostPrefix.size());
  return where.host_of ? where.host_of(t) : std::string();
}

void validate_faults(const std::vector<FaultSpec>& faults, const Placement& where, double duration_s) {
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultSpec& f = faults[i];
    const auto bad = [&](const std::string& key, const std::string& value, const std::string& why) {
      throw FaultError(i, key, value, why);
    };
    if (!(f.at >= 0.0) || !std::isfinite(f.at)) bad("at", num(f.at), "must be a plant time >= 0 [s]");
    if (f.at > duration_s)
      bad("at", num(f.at), "after the end of the run (duration " + num(duration_s) + " s)");
    if (!std::isfinite(f.duration) || f.duration < 0.0) bad("duration", num(f.duration), "must be >= 0 [s]");
    const bool timed = f.network() || f.kind == FaultSpec::Kind::Hang;
    if (timed && !(f.duration > 0.0))
      bad("duration", num(f.duration), std::string("required: how long the ") +
                                           std::string(to_string(f.kind)) + " lasts [s], > 0");
    if (!timed && f.duration != 0.0)
      bad("duration", num(f.duration), std::string(to_string(f.kind)) + " is instantaneous: no duration");
    // The target.
    if (f.target.empty()) bad("target", "", "required: a service, or host:<name>");
    if (is_host_ref(f.target)) {
      if (!f.network()) bad("target", f.target, "process faults name a service, not a host");
      const std::string h = fault_host(f.target, where);
      if (!where.host_exists || !where.host_exists(h))
        bad("target", f.target, "no such host (host:<name> needs a hosts file naming it)");
    } else if (fault_host(f.target, where).empty()) {
      bad("target", f.target, "no such service running in this experiment");
    }
    // Fields of other kinds are an error, not ignored.
    const bool loss = f.kind == FaultSpec::Kind::Loss, burst = f.kind == FaultSpec::Kind::Burst;
    if (loss && !(f.rate > 0.0 && f.rate <= 1.0)) bad("rate", num(f.rate), "loss needs a rate in (0, 1]");
    if (!loss && f.rate != 0.0) bad("rate", num(f.rate), "only for kind loss");
    if (burst && (f.burst < 1 || f.every <= f.burst))
      bad("burst", std::to_string(f.burst), "burst needs 1 <= burst < every (every = " + std::to_string(f.every) + ")");
    if (!burst && (f.burst != 0 || f.every != 0))
      bad(f.burst ? "burst" : "every", std::to_string(f.burst ? f.burst : f.every), "only for kind burst");
    if (!f.network() && !f.peer.empty()) bad("peer", f.peer, "only for network faults");
    if (!f.network() && f.direction != FaultSpec::Direction::Both)
      bad("direction", std::string(to_string(f.direction)), "only for network faults");
    if (!f.peer.empty()) {
      const std::string ph = fault_host(f.peer, where);
      if (ph.empty() || (is_host_ref(f.peer) && !(where.host_exists && where.host_exists(ph))))
        bad("peer", f.peer, "no such service or host");
      if (ph == fault_host(f.target, where))
        bad("peer", f.peer, "on the same host as the target: their traffic never crosses the wire");
    }
  }
}

bool fault_acts_on_path(const FaultSpec& f, const std::string& src, const std::string& dst,
                        const Placement& where) {
  if (!f.network() || src == dst) return false;
  const std::string t = fault_host(f.target, where);
  const std::string p = f.peer.empty() ? std::string() : fault_host(f.peer, where);
  const bool out = src == t && (p.empty() || dst == p);
  const bool in = dst == t && (p.empty() || src == p);
  switch (f.direction) {
    case FaultSpec::Direction::Both: return out || in;
    case FaultSpec::Direction::Out: return out;
    case FaultSpec::Direction::In: return in;
  }
  return false;
}

std::vector<FaultWindow> lockstep_windows(const std::vector<FaultSpec>& faults, const std::string& src,
                                          const std::string& dst, const Placement& where, double step_s) {
  if (!(step_s > 0.0)) throw std::invalid_argument("lockstep_windows: step must be > 0 s");
  std::vector<FaultWindow> v;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultSpec& f = faults[i];
    if (!fault_acts_on_path(f, src, dst, where)) continue;
    FaultWindow w;
    w.first_seq = first_step_at_or_after(f.at, step_s);
    w.end_seq = first_step_at_or_after(f.end(), step_s);
    w.fault_index = i;
    switch (f.kind) {
      case FaultSpec::Kind::Partition: w.effect = FaultWindow::Effect::Drop; break;
      case FaultSpec::Kind::Loss:
        w.effect = f.rate >= 1.0 ? FaultWindow::Effect::Drop : FaultWindow::Effect::Loss;
        w.rate = f.rate;
        break;
      case FaultSpec::Kind::Burst:
        w.effect = FaultWindow::Effect::Burst;
        w.burst = f.burst;
        w.every = f.every;
        break;
      default: continue;
    }
    if (w.end_seq > w.first_seq) v.push_back(w);
  }
  return v;
}

}  // namespace dcalnet::linkemu
