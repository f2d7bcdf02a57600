// dds::append_json (the recorder's and the watcher's hot path) against dds::to_json: the same JSON
// value for every field, on random values and the edge cases of a double's text form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <nlohmann/json.hpp>

#include "dds/json.hpp"

namespace dcalnet {
namespace {

using nlohmann::json;

// values whose text form is special: integral (".0" keeps them doubles), -0.0 (its sign), the
// extremes, subnormals, shortest-form boundaries, and non-finite ones ("NaN", "Infinity", …)
const double kEdges[] = {0.0, -0.0, 1.0, -3.0, 1e21, 1e22, 1e-7, 0.1, 1.0 / 3.0, 9.985006000000002e-09,
                         std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
                         std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
                         std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN(), 123456789012345680.0, 5e-324, 2.2250738585072009e-308};

template <class M>
void expect_same(const M& m) {
  std::string text;
  dds::append_json(text, m);
  json want;
  dds::to_json(want, m);
  const json got = json::parse(text);  // throws (fails the test) on invalid JSON
  EXPECT_EQ(got.dump(), want.dump()) << text;
  // doubles bit for bit (-0.0 and the last digit included): compare the parsed doubles' bits
  for (const auto& [k, v] : want.items()) {
    const auto bits = [](const json& x) {
      std::vector<std::uint64_t> b;
      const auto one = [&](const json& y) {
        if (y.is_number_float()) {
          const double d = y.get<double>();
          std::uint64_t u;
          std::memcpy(&u, &d, sizeof u);
          b.push_back(u);
        }
      };
      if (x.is_array()) for (const auto& y : x) one(y);
      else one(x);
      return b;
    };
    EXPECT_EQ(bits(got.at(k)), bits(v)) << k;
  }
}

TEST(FastJson, SameValueAsTheGeneratedToJson) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::uniform_int_distribution<int> ex(-300, 300);
  const auto rnd = [&] { return u(rng) * std::pow(10.0, ex(rng)); };
  for (int i = 0; i < 2000; ++i) {
    const double e = kEdges[static_cast<std::size_t>(i) % std::size(kEdges)];
    dds::JointStateMsg js;
    js.robot_id = static_cast<std::uint32_t>(rng());
    js.seq = rng();
    js.plant_time = i % 3 ? rnd() : e;
    js.send_stamp_ns = static_cast<std::int64_t>(rng());
    js.q = Vec::Constant(2, rnd());
    js.q[1] = e;
    js.qd = Vec::Constant(i % 7, rnd());  // 0 … 6 joints
    expect_same(js);
    dds::TorqueCommandMsg tc;
    tc.seq = rng();
    tc.state_seq = rng();
    tc.send_stamp_ns = -static_cast<std::int64_t>(rng() >> 1);
    tc.tau = Vec::Constant(2, e);
    tc.law = i % 2 ? "dcal" : std::string("a\"b\\c\n\t\x01 é");  // escapes and UTF-8 pass through
    expect_same(tc);
    dds::ParamEstimateMsg pe;
    pe.seq = static_cast<std::uint64_t>(i);
    pe.t = rnd();
    pe.theta_hat = ParamVec::Constant(3, rnd());
    pe.theta_hat[0] = e;
    pe.law = "ecal";
    expect_same(pe);
    dds::PlantTruthMsg pt;
    pt.seq = static_cast<std::uint64_t>(i);
    pt.t = e;
    pt.payload_mass = rnd();
    pt.theta = ParamVec::Constant(3, rnd());
    pt.q = Vec::Constant(2, rnd());
    pt.qd = Vec::Constant(2, e);
    expect_same(pt);
  }
}

}  // namespace
}  // namespace dcalnet
