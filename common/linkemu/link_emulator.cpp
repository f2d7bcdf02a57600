#include "linkemu/link_emulator.hpp"

#include <algorithm>
#include <stdexcept>

namespace dcalnet::linkemu {

TimeBase TimeBase::lockstep(double step_period_s) {
  if (!(step_period_s > 0.0) || !std::isfinite(step_period_s))
    throw std::invalid_argument("linkemu: lockstep step period must be > 0 s, got " +
                                std::to_string(step_period_s));
  return {Kind::Lockstep, step_period_s};
}

LinkEmulator::LinkEmulator(LinkConfig config, std::uint64_t seed)
    : config_(std::move(config)), seed_(seed), rng_(seed, hash_name(config_.name)) {
  validate(config_);
}

bool LinkEmulator::ge_state(std::uint64_t seq) {
  const auto& l = config_.loss;
  auto get = [&](std::uint64_t s) { return (ge_bits_[(s % kGeHistory) / 64] >> (s % 64)) & 1U; };
  auto set = [&](std::uint64_t s, bool bad) {
    auto& w = ge_bits_[(s % kGeHistory) / 64];
    const std::uint64_t m = std::uint64_t{1} << (s % 64);
    w = bad ? (w | m) : (w & ~m);
  };
  if (seq + kGeHistory < ge_next_) ge_next_ = 0;  // too old for the history: replay from seq 0
  while (ge_next_ <= seq) {
    const std::uint64_t s = ge_next_;
    bool bad = false;
    if (s == 0) {
      // Start in the stationary distribution so the loss rate has no start-up transient.
      bad = rng_.uniform(0, Stream::GeInitial) < l.stationary_bad();
    } else {
      const bool prev = get(s - 1) != 0;
      const double u = rng_.uniform(s, Stream::GeTransition);
      bad = prev ? !(u < l.p_bg) : (u < l.p_gb);
    }
    set(s, bad);
    ++ge_next_;
  }
  return get(seq) != 0;
}

double LinkEmulator::copy_delay(std::uint64_t seq, int copy, bool& reordered) {
  double d = config_.delay_s;
  const auto& j = config_.jitter;
  const Stream a = copy == 0 ? Stream::Jitter0 : Stream::Jitter1;
  const Stream b = copy == 0 ? Stream::Jitter0b : Stream::Jitter1b;
  switch (j.distribution) {
    case JitterConfig::Distribution::None: break;
    case JitterConfig::Distribution::Uniform: d += j.width_s * (2.0 * rng_.uniform(seq, a) - 1.0); break;
    case JitterConfig::Distribution::Normal: d += j.width_s * rng_.normal(seq, a, b); break;
  }
  d = std::max(d, 0.0);
  reordered = config_.reorder.p > 0.0 &&
              rng_.uniform(seq, copy == 0 ? Stream::Reorder0 : Stream::Reorder1) < config_.reorder.p;
  if (reordered) d += config_.reorder.extra_delay_s;
  return d;
}

void LinkEmulator::set_fault_windows(std::vector<FaultWindow> windows) {
  for (const auto& w : windows) {
    if (w.end_seq < w.first_seq)
      throw std::invalid_argument("linkemu: fault window ends before it begins");
    if (w.effect == FaultWindow::Effect::Loss && !(w.rate > 0.0 && w.rate <= 1.0))
      throw std::invalid_argument("linkemu: fault window loss rate must be in (0, 1]");
    if (w.effect == FaultWindow::Effect::Burst && (w.burst < 1 || w.every <= w.burst))
      throw std::invalid_argument("linkemu: fault window needs 1 <= burst < every");
  }
  windows_ = std::move(windows);
}

bool LinkEmulator::fault_drops(std::uint64_t seq) {
  for (const auto& w : windows_) {
    if (seq < w.first_seq || seq >= w.end_seq) continue;
    switch (w.effect) {
      case FaultWindow::Effect::Drop: return true;
      case FaultWindow::Effect::Loss:
        if (rng_.uniform(seq, Stream::FaultLoss) < w.rate) return true;
        break;
      case FaultWindow::Effect::Burst:
        if ((seq - w.first_seq) % w.every < w.burst) return true;
        break;
    }
  }
  return false;
}

Decision LinkEmulator::decide(std::uint64_t seq) {
  Decision dec;
  if (!windows_.empty() && fault_drops(seq)) {
    dec.copies = 0;
    dec.fault = true;
    return dec;
  }
  const auto& l = config_.loss;
  double p_loss = 0.0;
  switch (l.model) {
    case LossConfig::Model::None: break;
    case LossConfig::Model::Bernoulli: p_loss = l.p; break;
    case LossConfig::Model::GilbertElliott:
      dec.bad_state = ge_state(seq);
      p_loss = dec.bad_state ? l.loss_bad : l.loss_good;
      break;
  }
  if (p_loss > 0.0 && rng_.uniform(seq, Stream::Loss) < p_loss) {
    dec.copies = 0;
    return dec;
  }
  dec.copies = (config_.duplicate_p > 0.0 && rng_.uniform(seq, Stream::Duplicate) < config_.duplicate_p) ? 2 : 1;
  for (int c = 0; c < dec.copies; ++c) {
    auto& cp = dec.copy[static_cast<std::size_t>(c)];
    cp.delay_s = copy_delay(seq, c, cp.reordered);
  }
  return dec;
}

}  // namespace dcalnet::linkemu
