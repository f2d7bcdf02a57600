// LinkEmulator::decide: the drawn loss / delay / duplication statistics match the configuration
// within sampling tolerances, and the pattern is a pure function of (seed, link, seq).
//
// Tolerances: every check is |measured − expected| <= 5σ of the estimator over N samples (a
// correct emulator fails one with probability ~6e-7); σ is derived next to each check. Several
// seeds are tried so that a single lucky seed cannot hide a bias.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "linkemu/link_emulator.hpp"

namespace dcalnet::linkemu {
namespace {

constexpr std::uint64_t kSeeds[] = {1, 2, 42, 0xdeadbeef};

LinkConfig named(const char* name) {
  LinkConfig c;
  c.name = name;
  return c;
}

struct Moments {
  double mean = 0.0, var = 0.0;
};
Moments moments(const std::vector<double>& x) {
  Moments m;
  m.mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  for (const double v : x) m.var += (v - m.mean) * (v - m.mean);
  m.var /= static_cast<double>(x.size() - 1);
  return m;
}

TEST(LinkEmulator, BernoulliLossRate) {
  auto c = named("state");
  c.loss.model = LossConfig::Model::Bernoulli;
  c.loss.p = 0.05;
  constexpr int kN = 200'000;
  // Binomial estimator: σ = sqrt(p(1−p)/N) = 4.9e-4, 5σ = 2.4e-3.
  const double tol = 5.0 * std::sqrt(c.loss.p * (1.0 - c.loss.p) / kN);
  for (const auto seed : kSeeds) {
    LinkEmulator e(c, seed);
    int lost = 0;
    for (std::uint64_t s = 0; s < kN; ++s) lost += e.decide(s).copies == 0;
    EXPECT_NEAR(static_cast<double>(lost) / kN, c.loss.p, tol) << "seed " << seed;
  }
}

TEST(LinkEmulator, GilbertElliottStationaryLossAndState) {
  auto c = named("state");
  c.loss.model = LossConfig::Model::GilbertElliott;
  c.loss.p_gb = 0.01;
  c.loss.p_bg = 0.25;
  c.loss.loss_good = 0.001;
  c.loss.loss_bad = 0.8;
  constexpr int kN = 400'000;
  const double pb = c.loss.stationary_bad(), pg = 1.0 - pb;  // π_B = p_gb/(p_gb+p_bg) = 0.0385
  const double ell = c.loss.stationary_loss();               // π_G·l_G + π_B·l_B = 0.0317
  const double lambda = 1.0 - c.loss.p_gb - c.loss.p_bg;     // the chain's second eigenvalue
  // Losses are correlated through the state: Cov(L_0, L_j) = π_G π_B (l_B − l_G)² λ^j (j >= 1),
  // so N·Var(loss fraction) → ℓ(1−ℓ) + 2 π_G π_B (l_B − l_G)² λ/(1−λ)  (0.165 here vs 0.031 for
  // independent loss), and for the bad-state fraction N·Var → π_G π_B (1+λ)/(1−λ).
  const double dl = c.loss.loss_bad - c.loss.loss_good;
  const double tol_loss =
      5.0 * std::sqrt((ell * (1.0 - ell) + 2.0 * pg * pb * dl * dl * lambda / (1.0 - lambda)) / kN);
  const double tol_bad = 5.0 * std::sqrt(pg * pb * (1.0 + lambda) / (1.0 - lambda) / kN);
  for (const auto seed : kSeeds) {
    LinkEmulator e(c, seed);
    int lost = 0, bad = 0;
    for (std::uint64_t s = 0; s < kN; ++s) {
      const auto d = e.decide(s);
      lost += d.copies == 0;
      bad += d.bad_state;
    }
    EXPECT_NEAR(static_cast<double>(lost) / kN, ell, tol_loss) << "seed " << seed;
    EXPECT_NEAR(static_cast<double>(bad) / kN, pb, tol_bad) << "seed " << seed;
  }
}

TEST(LinkEmulator, GilbertBurstLengthIsGeometric) {
  // Gilbert (l_G = 0, l_B = 1): a loss burst is a bad-state sojourn, geometric with mean 1/p_bg.
  auto c = named("state");
  c.loss.model = LossConfig::Model::GilbertElliott;
  c.loss.p_gb = 0.01;
  c.loss.p_bg = 0.19;
  c.loss.loss_good = 0.0;
  c.loss.loss_bad = 1.0;
  constexpr int kN = 400'000;
  for (const auto seed : kSeeds) {
    LinkEmulator e(c, seed);
    std::vector<double> bursts;
    int run = 0;
    for (std::uint64_t s = 0; s < kN; ++s) {
      if (e.decide(s).copies == 0) {
        ++run;
      } else if (run > 0) {
        bursts.push_back(run);
        run = 0;
      }
    }
    // M bursts of geometric length: σ(mean) = sqrt((1 − p_bg)/p_bg² / M) (≈ 0.077 for M ≈ 3800).
    const double mean = 1.0 / c.loss.p_bg;
    const double m = static_cast<double>(bursts.size());
    const double tol = 5.0 * std::sqrt((1.0 - c.loss.p_bg) / (c.loss.p_bg * c.loss.p_bg) / m);
    EXPECT_NEAR(moments(bursts).mean, mean, tol) << "seed " << seed;
    // Burst count ≈ N π_G p_gb = 3800 (entries into the bad state); a loose ±20 %, it only guards
    // the entry rate (the mean length above is the sharp check).
    const double entries = kN * (1.0 - c.loss.stationary_bad()) * c.loss.p_gb;
    EXPECT_NEAR(m, entries, 0.2 * entries);
  }
}

TEST(LinkEmulator, UniformJitterMomentsAndBounds) {
  auto c = named("state");
  c.delay_s = 0.010;
  c.jitter = {JitterConfig::Distribution::Uniform, 0.002};
  constexpr int kN = 100'000;
  const double a = c.jitter.width_s;
  // delay + U[−a, a]: mean d, variance a²/3. σ(mean) = a/sqrt(3N); for the sample variance
  // Var(s²) = (μ4 − σ⁴)/N with μ4 = a⁴/5, σ⁴ = a⁴/9 → σ(s²) = a² sqrt(4/45 / N).
  const double tol_mean = 5.0 * a / std::sqrt(3.0 * kN);
  const double tol_var = 5.0 * a * a * std::sqrt(4.0 / 45.0 / kN);
  for (const auto seed : kSeeds) {
    LinkEmulator e(c, seed);
    std::vector<double> d(kN);
    for (std::uint64_t s = 0; s < kN; ++s) d[s] = e.decide(s).copy[0].delay_s;
    const auto m = moments(d);
    EXPECT_NEAR(m.mean, c.delay_s, tol_mean);
    EXPECT_NEAR(m.var, a * a / 3.0, tol_var);
    const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
    EXPECT_GE(*lo, c.delay_s - a);
    EXPECT_LE(*hi, c.delay_s + a);
    // With N draws the extremes come within a·20/N of the edges with probability 1 − e^−10 each.
    EXPECT_LT(*lo, c.delay_s - a + a * 20.0 / kN);
    EXPECT_GT(*hi, c.delay_s + a - a * 20.0 / kN);
  }
}

TEST(LinkEmulator, NormalJitterMomentsAndShape) {
  auto c = named("command");
  c.delay_s = 0.010;
  c.jitter = {JitterConfig::Distribution::Normal, 0.001};  // delay = 10σ: clamping at 0 never bites
  constexpr int kN = 100'000;
  const double sd = c.jitter.width_s;
  // σ(mean) = σ/sqrt(N); Var(s²) = 2σ⁴/N; P(|x − d| < σ) = 0.6827 with binomial σ.
  const double p1 = std::erf(1.0 / std::sqrt(2.0));
  for (const auto seed : kSeeds) {
    LinkEmulator e(c, seed);
    std::vector<double> d(kN);
    int within = 0;
    for (std::uint64_t s = 0; s < kN; ++s) {
      d[s] = e.decide(s).copy[0].delay_s;
      within += std::abs(d[s] - c.delay_s) < sd;
    }
    const auto m = moments(d);
    EXPECT_NEAR(m.mean, c.delay_s, 5.0 * sd / std::sqrt(kN));
    EXPECT_NEAR(m.var, sd * sd, 5.0 * std::sqrt(2.0 / kN) * sd * sd);
    EXPECT_NEAR(static_cast<double>(within) / kN, p1, 5.0 * std::sqrt(p1 * (1.0 - p1) / kN));
  }
}

TEST(LinkEmulator, JitterNeverMakesNegativeDelay) {
  auto c = named("state");
  c.delay_s = 0.0005;
  c.jitter = {JitterConfig::Distribution::Normal, 0.001};
  LinkEmulator e(c, 3);
  for (std::uint64_t s = 0; s < 10'000; ++s) EXPECT_GE(e.decide(s).copy[0].delay_s, 0.0);
}

TEST(LinkEmulator, DuplicationRateAndCopyDelays) {
  auto c = named("state");
  c.loss.model = LossConfig::Model::Bernoulli;
  c.loss.p = 0.05;
  c.duplicate_p = 0.1;
  c.delay_s = 0.002;
  c.jitter = {JitterConfig::Distribution::Uniform, 0.001};
  constexpr int kN = 200'000;
  for (const auto seed : kSeeds) {
    LinkEmulator e(c, seed);
    int delivered = 0, dup = 0, same_delay = 0;
    for (std::uint64_t s = 0; s < kN; ++s) {
      const auto d = e.decide(s);
      if (d.copies == 0) continue;
      ++delivered;
      if (d.copies == 2) {
        ++dup;
        same_delay += d.copy[0].delay_s == d.copy[1].delay_s;
      }
    }
    // Duplication is drawn per delivered sample: binomial over `delivered`, 5σ.
    const double p = c.duplicate_p;
    EXPECT_NEAR(static_cast<double>(dup) / delivered, p, 5.0 * std::sqrt(p * (1.0 - p) / delivered));
    EXPECT_EQ(same_delay, 0);  // each copy draws its own jitter
  }
}

TEST(LinkEmulator, ReorderProbabilityAndExtraDelay) {
  auto c = named("state");
  c.delay_s = 0.001;
  c.reorder = {0.02, 0.005};
  constexpr int kN = 200'000;
  LinkEmulator e(c, 9);
  int reordered = 0;
  for (std::uint64_t s = 0; s < kN; ++s) {
    const auto d = e.decide(s);
    if (d.copy[0].reordered) {
      ++reordered;
      EXPECT_DOUBLE_EQ(d.copy[0].delay_s, 0.006);
    } else {
      EXPECT_DOUBLE_EQ(d.copy[0].delay_s, 0.001);
    }
  }
  EXPECT_NEAR(static_cast<double>(reordered) / kN, 0.02, 5.0 * std::sqrt(0.02 * 0.98 / kN));
}

TEST(LinkEmulator, NothingIsReorderedUnlessAsked) {
  auto c = named("state");
  c.delay_s = 0.002;
  c.jitter = {JitterConfig::Distribution::Normal, 0.002};
  c.duplicate_p = 0.5;
  LinkEmulator e(c, 5);
  for (std::uint64_t s = 0; s < 50'000; ++s) {
    const auto d = e.decide(s);
    EXPECT_FALSE(d.copy[0].reordered);
    EXPECT_FALSE(d.copy[1].reordered);
  }
}

bool same(const Decision& a, const Decision& b) {
  return a.copies == b.copies && a.bad_state == b.bad_state &&
         a.copy[0].delay_s == b.copy[0].delay_s && a.copy[1].delay_s == b.copy[1].delay_s &&
         a.copy[0].reordered == b.copy[0].reordered && a.copy[1].reordered == b.copy[1].reordered;
}

LinkConfig everything(const char* name) {
  auto c = named(name);
  c.delay_s = 0.002;
  c.jitter = {JitterConfig::Distribution::Normal, 0.0005};
  c.loss.model = LossConfig::Model::GilbertElliott;
  c.loss.p_gb = 0.05;
  c.loss.p_bg = 0.3;
  c.loss.loss_good = 0.02;
  c.loss.loss_bad = 0.7;
  c.duplicate_p = 0.05;
  c.reorder = {0.05, 0.003};
  return c;
}

TEST(LinkEmulator, SameSeedSamePattern) {
  LinkEmulator a(everything("state"), 77), b(everything("state"), 77);
  for (std::uint64_t s = 0; s < 20'000; ++s) ASSERT_TRUE(same(a.decide(s), b.decide(s))) << s;
}

TEST(LinkEmulator, DifferentSeedOrLinkDifferentPattern) {
  auto c = named("state");
  c.loss.model = LossConfig::Model::Bernoulli;
  c.loss.p = 0.1;
  constexpr int kN = 10'000;
  // Two independent patterns disagree on a seq with probability q = 2p(1−p) = 0.18: expect
  // N q = 1800 disagreements, σ = sqrt(N q (1−q)) = 38; require at least N q − 5σ.
  const double q = 2.0 * c.loss.p * (1.0 - c.loss.p);
  const double min_diff = kN * q - 5.0 * std::sqrt(kN * q * (1.0 - q));
  auto disagreements = [&](LinkEmulator x, LinkEmulator y) {
    int n = 0;
    for (std::uint64_t s = 0; s < kN; ++s) n += (x.decide(s).copies == 0) != (y.decide(s).copies == 0);
    return n;
  };
  auto other = c;
  other.name = "command";
  EXPECT_GE(disagreements(LinkEmulator(c, 1), LinkEmulator(c, 2)), min_diff);
  EXPECT_GE(disagreements(LinkEmulator(c, 1), LinkEmulator(other, 1)), min_diff);
  EXPECT_EQ(disagreements(LinkEmulator(c, 1), LinkEmulator(c, 1)), 0);
}

TEST(LinkEmulator, DecisionsDoNotDependOnCallOrder) {
  // Pure function of (seed, link, seq): skipping, revisiting and jumping back give the same answer
  // as a run in order — Gilbert–Elliott included (its chain is replayed or read from history).
  LinkEmulator ref(everything("state"), 5);
  std::vector<Decision> in_order;
  for (std::uint64_t s = 0; s < 5000; ++s) in_order.push_back(ref.decide(s));
  LinkEmulator e(everything("state"), 5);
  for (std::uint64_t s = 4999; s > 4000; s -= 7) ASSERT_TRUE(same(e.decide(s), in_order[s])) << s;
  for (std::uint64_t s = 0; s < 5000; s += 3) ASSERT_TRUE(same(e.decide(s), in_order[s])) << s;
  for (std::uint64_t s = 4990; s < 5000; ++s) ASSERT_TRUE(same(e.decide(s), in_order[s])) << s;
  ASSERT_TRUE(same(e.decide(17), in_order[17]));  // far behind the history: replay from 0
}

TEST(LinkEmulator, AddingJitterDoesNotChangeWhichSamplesAreLost) {
  // Each decision has its own draw stream, so studies that vary delay keep the same loss pattern.
  auto lossy = named("state");
  lossy.loss.model = LossConfig::Model::Bernoulli;
  lossy.loss.p = 0.2;
  auto lossy_jittered = lossy;
  lossy_jittered.delay_s = 0.003;
  lossy_jittered.jitter = {JitterConfig::Distribution::Uniform, 0.001};
  LinkEmulator a(lossy, 11), b(lossy_jittered, 11);
  for (std::uint64_t s = 0; s < 10'000; ++s) ASSERT_EQ(a.decide(s).copies, b.decide(s).copies) << s;
}

TEST(LinkEmulator, PassThroughLinkDeliversEverythingAtOnce) {
  LinkEmulator e(named("none"), 1);
  for (std::uint64_t s = 0; s < 1000; ++s) {
    const auto d = e.decide(s);
    EXPECT_EQ(d.copies, 1);
    EXPECT_EQ(d.copy[0].delay_s, 0.0);
  }
}

TEST(LinkEmulator, InvalidConfigThrows) {
  auto c = named("state");
  c.loss.p = -0.5;
  EXPECT_THROW(LinkEmulator(c, 1), LinkConfigError);
}

TEST(TimeBase, LockstepRoundsDelaysUpToWholeSteps) {
  const auto t = TimeBase::lockstep(1e-3);
  EXPECT_EQ(t.ticks(0.0), 0);
  EXPECT_EQ(t.ticks(0.002), 2);     // exact multiple stays
  EXPECT_EQ(t.ticks(0.0025), 3);    // ceil
  EXPECT_EQ(t.ticks(0.0000001), 1); // any positive delay costs a step
  EXPECT_EQ(TimeBase::lockstep(0.1).ticks(1.1), 11);  // 1.1/0.1 = 11.000000000000002 in doubles
  EXPECT_EQ(TimeBase::lockstep(0.1).ticks(0.3), 3);   // 0.3/0.1 = 2.9999999999999996
  EXPECT_EQ(TimeBase::realtime().ticks(0.0025), 2'500'000);
  EXPECT_THROW(TimeBase::lockstep(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace dcalnet::linkemu
