#pragma once
// Counter-based randomness for the link emulator: every draw is a pure function of
// (seed, link, sequence number, stream), so a run's drop/delay pattern does not depend on arrival
// order, thread timing or which DDS vendor carried the data.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string_view>

namespace dcalnet::linkemu {

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer whose outputs pass
/// BigCrush when fed a counter.
constexpr std::uint64_t mix64(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// FNV-1a 64 of a link name: stable across compilers and runs (std::hash is neither).
constexpr std::uint64_t hash_name(std::string_view s) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// Independent draw streams of one sample; each decision uses its own stream so that adding, say,
/// jitter to a config does not change which samples are lost.
enum class Stream : std::uint64_t {
  Loss = 1,
  GeTransition = 2,
  GeInitial = 3,
  Duplicate = 4,
  Jitter0 = 5,   ///< copy 0: uniform, or first Box–Muller uniform
  Jitter0b = 6,  ///< copy 0: second Box–Muller uniform
  Jitter1 = 7,
  Jitter1b = 8,
  Reorder0 = 9,
  Reorder1 = 10,
  FaultLoss = 11,  ///< random loss inside a fault window (faults.hpp)
};

class CounterRng {
 public:
  constexpr CounterRng(std::uint64_t seed, std::uint64_t link_hash) noexcept
      : key_(mix64(mix64(seed) ^ (link_hash + 0x9e3779b97f4a7c15ULL))) {}

  /// 64 random bits for (seq, stream).
  constexpr std::uint64_t bits(std::uint64_t seq, Stream s) noexcept {
    return mix64(mix64(key_ + seq * 0x9e3779b97f4a7c15ULL) +
                 static_cast<std::uint64_t>(s) * 0xd1b54a32d192ed03ULL);
  }
  /// Uniform in [0, 1), 53 random bits.
  constexpr double uniform(std::uint64_t seq, Stream s) noexcept {
    return static_cast<double>(bits(seq, s) >> 11) * 0x1.0p-53;
  }
  /// Standard normal by Box–Muller from two streams (u1 in (0, 1] keeps the log finite).
  double normal(std::uint64_t seq, Stream a, Stream b) noexcept {
    const double u1 = 1.0 - uniform(seq, a);
    const double u2 = uniform(seq, b);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t key_;
};

}  // namespace dcalnet::linkemu
