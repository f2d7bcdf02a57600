// Cross-check of M(q) and C(q,q̇)q̇ against an independent dynamics library (Orocos KDL).
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <random>

#include "model/scara_model.hpp"
#include "test_arms.hpp"

namespace dcalnet {
namespace {

/// Planar chain of two RotZ joints along x. A KDL segment's inertia lives in its tip frame, so a
/// centroid at mid-length is at (−l/2, 0, 0) (ENVIRONMENT.md); the payload is a point at the tip.
KDL::Chain kdl_scara(const model::ScaraParams& p, double payload) {
  KDL::Chain chain;
  const KDL::RigidBodyInertia link1(p.m1, KDL::Vector(-p.l1 / 2, 0, 0),
                                    KDL::RotationalInertia(0, 0, p.I1, 0, 0, 0));
  KDL::RigidBodyInertia link2(p.m2, KDL::Vector(-p.l2 / 2, 0, 0),
                              KDL::RotationalInertia(0, 0, p.I2, 0, 0, 0));
  link2 = link2 + KDL::RigidBodyInertia(payload, KDL::Vector::Zero(), KDL::RotationalInertia::Zero());
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame(KDL::Vector(p.l1, 0, 0)), link1));
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame(KDL::Vector(p.l2, 0, 0)), link2));
  return chain;
}

class KdlCrossCheck : public ::testing::TestWithParam<double> {};

TEST_P(KdlCrossCheck, MassMatrixAndCoriolisAgree) {
  const double payload = GetParam();
  const model::ScaraParams p = test::paper_arm();
  const model::ScaraModel arm(p);
  const ParamVec th = arm.theta(payload);
  const KDL::Chain chain = kdl_scara(p, payload);
  KDL::ChainDynParam dyn(chain, KDL::Vector::Zero());  // horizontal plane: g = 0
  std::mt19937_64 rng(42);
  KDL::JntArray q(2), qd(2), cor(2);
  KDL::JntSpaceInertiaMatrix H(2);
  JointMatrix M;
  Vec v;
  for (int k = 0; k < 200; ++k) {
    const Vec xq = test::random_vec(rng, 2, 3.2), xqd = test::random_vec(rng, 2, 5.0);
    for (unsigned i = 0; i < 2; ++i) {
      q(i) = xq[i];
      qd(i) = xqd[i];
    }
    ASSERT_EQ(dyn.JntToMass(q, H), 0);
    ASSERT_EQ(dyn.JntToCoriolis(q, qd, cor), 0);
    arm.mass_matrix(th, xq, M);
    arm.bilinear_v(th, xq, xqd, xqd, v);
    // Two independent computations of the same quantities: agreement to rounding (brief: 1e-9).
    for (unsigned i = 0; i < 2; ++i) {
      for (unsigned j = 0; j < 2; ++j) EXPECT_NEAR(M(i, j), H(i, j), 1e-9) << i << j;
      EXPECT_NEAR(v[i], cor(i), 1e-9) << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Payloads, KdlCrossCheck, ::testing::Values(0.0, 3.7, 10.0));

}  // namespace
}  // namespace dcalnet
