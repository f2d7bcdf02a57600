// The SCARA model of section 2.2: Θ, W (14), Christoffel matrices (3), skew-symmetry.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "model/scara_model.hpp"
#include "test_arms.hpp"

namespace dcalnet {
namespace {

using model::ScaraModel;

TEST(ScaraModel, ThetaMatchesScenarioTable) {
  const ScaraModel arm(test::paper_arm());
  // SCENARIOS.md prints Θ to 3 decimals: unloaded (3.473, 0.196, 0.242), 10 kg (6.673, 1.796, 1.842).
  const ParamVec t0 = arm.theta(0.0), t10 = arm.theta(10.0);
  EXPECT_NEAR(t0[0], 3.473, 5e-4);
  EXPECT_NEAR(t0[1], 0.196, 5e-4);
  EXPECT_NEAR(t0[2], 0.242, 5e-4);
  EXPECT_NEAR(t10[0], 6.673, 5e-4);
  EXPECT_NEAR(t10[1], 1.796, 5e-4);
  EXPECT_NEAR(t10[2], 1.842, 5e-4);
  // ΔΘ = m_L (l1² + l2², l2², l1 l2), exactly linear in m_L (rounding only).
  const ParamVec d = arm.theta(2.5) - t0;
  EXPECT_NEAR(d[0], 2.5 * 0.32, 1e-12);
  EXPECT_NEAR(d[1], 2.5 * 0.16, 1e-12);
  EXPECT_NEAR(d[2], 2.5 * 0.16, 1e-12);
}

TEST(ScaraModel, RejectsBadParameters) {
  model::ScaraParams p;
  p.l1 = -0.4;
  EXPECT_THROW(ScaraModel{p}, std::invalid_argument);
  p = {};
  p.c_l2 = std::nan("");
  EXPECT_THROW(ScaraModel{p}, std::invalid_argument);
  const ScaraModel arm(test::paper_arm());
  EXPECT_THROW(arm.theta(-1.0), std::invalid_argument);
  ParamVec bad(2);
  JointMatrix M;
  EXPECT_THROW(arm.mass_matrix(bad, Vec::Zero(2), M), std::invalid_argument);
  try {
    p = {};
    p.m2 = 0.0;
    ScaraModel{p};
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("m2"), std::string::npos) << e.what();
  }
}

TEST(ScaraModel, RegressorTimesThetaIsInverseDynamics) {
  const ScaraModel arm(test::paper_arm());
  std::mt19937_64 rng(7);
  Regressor W;
  JointMatrix M;
  Vec v;
  for (int k = 0; k < 200; ++k) {
    const Vec xp = test::random_vec(rng, 2, 3.2), xv = test::random_vec(rng, 2, 5.0);
    const Vec xh = test::random_vec(rng, 2, 5.0), u = test::random_vec(rng, 2, 20.0);
    const ParamVec th = arm.theta(std::uniform_real_distribution<double>(0, 10)(rng));
    arm.regressor(xp, xv, xh, u, W);
    ASSERT_EQ(W.rows(), 2);
    ASSERT_EQ(W.cols(), 3);
    arm.mass_matrix(th, xp, M);
    arm.bilinear_v(th, xp, xv, xh, v);
    const Vec rhs = M * u + v;
    // Same terms summed in another order: rounding only (|terms| ≲ 1e3 → 1e-10 absolute).
    EXPECT_LT((W * th - rhs).norm(), 1e-10) << "k = " << k;
  }
}

TEST(ScaraModel, ChristoffelIsSymmetricAndMatchesEq3ByFiniteDifferences) {
  const ScaraModel arm(test::paper_arm());
  std::mt19937_64 rng(11);
  const double h = 1e-5;  // central differences: O(h²)·|∂³M| ≈ 1e-10 truncation, 1e-11 rounding
  for (int k = 0; k < 50; ++k) {
    const Vec q = test::random_vec(rng, 2, 3.2);
    const ParamVec th = arm.theta(std::uniform_real_distribution<double>(0, 10)(rng));
    // dM[l] = ∂M/∂q_l by central differences.
    JointMatrix dM[2], Mp, Mm;
    for (int l = 0; l < 2; ++l) {
      Vec qp = q, qm = q;
      qp[l] += h;
      qm[l] -= h;
      arm.mass_matrix(th, qp, Mp);
      arm.mass_matrix(th, qm, Mm);
      dM[l] = (Mp - Mm) / (2.0 * h);
    }
    for (int i = 0; i < 2; ++i) {
      JointMatrix N;
      arm.christoffel(th, q, i, N);
      EXPECT_EQ(N(0, 1), N(1, 0));  // symmetric by construction, exactly
      for (int j = 0; j < 2; ++j) {
        for (int l = 0; l < 2; ++l) {
          const double ref = 0.5 * (dM[l](i, j) + dM[j](i, l) - dM[i](j, l));
          EXPECT_NEAR(N(j, l), ref, 1e-8) << "N^" << i << "_" << j << l;
        }
      }
    }
  }
}

TEST(ScaraModel, BilinearVIsChristoffelForm) {
  const ScaraModel arm(test::paper_arm());
  std::mt19937_64 rng(3);
  for (int k = 0; k < 50; ++k) {
    const Vec q = test::random_vec(rng, 2, 3.2), a = test::random_vec(rng, 2, 4), b = test::random_vec(rng, 2, 4);
    const ParamVec th = arm.theta(1.5);
    Vec v;
    arm.bilinear_v(th, q, a, b, v);
    for (int i = 0; i < 2; ++i) {
      JointMatrix N;
      arm.christoffel(th, q, i, N);
      EXPECT_NEAR(v[i], a.dot(N * b), 1e-12);  // (4), rounding only
    }
  }
}

TEST(ScaraModel, HalfMdotMinusXvNIsSkew) {
  // R = ½Ṁ − [x_vᵀNⁱ] (row i = x_vᵀNⁱ) is skew-symmetric (Theorem 1's proof), so e_vᵀ R e_v = 0.
  const ScaraModel arm(test::paper_arm());
  std::mt19937_64 rng(5);
  const double h = 1e-6;  // Ṁ = (M(q + h x_v) − M(q − h x_v)) / 2h, O(h²) ≈ 1e-12
  for (int k = 0; k < 100; ++k) {
    const Vec q = test::random_vec(rng, 2, 3.2), xv = test::random_vec(rng, 2, 5);
    const Vec ev = test::random_vec(rng, 2, 5);
    const ParamVec th = arm.theta(std::uniform_real_distribution<double>(0, 10)(rng));
    JointMatrix Mp, Mm;
    arm.mass_matrix(th, q + h * xv, Mp);
    arm.mass_matrix(th, q - h * xv, Mm);
    const JointMatrix Mdot = (Mp - Mm) / (2.0 * h);
    JointMatrix XN(2, 2);
    for (int i = 0; i < 2; ++i) {
      JointMatrix N;
      arm.christoffel(th, q, i, N);
      XN.row(i) = xv.transpose() * N;
    }
    const JointMatrix R = 0.5 * Mdot - XN;
    // |Ṁ| ≲ 2·1.9·5 ≈ 20: FD rounding 1e-16·|M|/h ≈ 1e-9 relative to that.
    EXPECT_NEAR(ev.dot(R * ev), 0.0, 1e-7);
    EXPECT_LT((R + R.transpose()).norm(), 1e-7);
  }
}

TEST(ArmModel, FrictionCompensationSignOfZeroIsZero) {
  const ScaraModel arm(test::paper_arm());
  Vec xv(2), c;
  xv << 0.0, -0.0;
  arm.friction_compensation(xv, c);
  EXPECT_EQ(c[0], 0.0);
  EXPECT_EQ(c[1], 0.0);
  xv << 2.0, -3.0;
  arm.friction_compensation(xv, c);
  EXPECT_DOUBLE_EQ(c[0], 2.0 + 5.3 * 2.0);
  EXPECT_DOUBLE_EQ(c[1], -0.5 - 1.1 * 3.0);
  xv << 1e-300, -1e-300;  // any non-zero velocity carries the full Coulomb term
  arm.friction_compensation(xv, c);
  EXPECT_DOUBLE_EQ(c[0], 2.0);
  EXPECT_DOUBLE_EQ(c[1], -0.5);
}

}  // namespace
}  // namespace dcalnet
