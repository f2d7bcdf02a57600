#include "analysis/sample.hpp"

namespace dcalnet::analysis {

void Sample::resize(int n, int r) {
  for (Vec* v : {&q, &qd, &xd, &vd, &ad, &tau, &e, &ev}) v->setZero(n);
  theta_hat.setZero(r);
  theta.setZero(r);
}

void Sample::set_errors(double lambda_p) {
  e = q - xd;
  ev = (qd - vd) + lambda_p * e;
}

}  // namespace dcalnet::analysis
