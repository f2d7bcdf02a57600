// The telemetry view: the status line's figures and the JSON lines of --record.
#include <gtest/gtest.h>

#include "service_fixtures.hpp"
#include "loop/telemetry_core.hpp"

namespace dcalnet {
namespace {

TEST(TelemetryView, StatusLineShowsErrorEstimateAndLoop) {
  const auto s = test::short_case1(2.0);
  loop::TelemetryView v(s);
  EXPECT_NE(v.status_line().find("V=-"), std::string::npos) << "nothing received yet";
  // At step 500 (t = 0.5 s) the quintic is at x_d = 0.5 rad on both joints.
  dds::PlantTruthMsg t;
  t.seq = 500;
  t.t = 0.5;
  t.q = Vec::Constant(2, 0.5 + 0.03);
  t.qd = Vec::Zero(2);
  t.theta = (ParamVec(3) << 3.0, 0.2, 0.25).finished();
  v.on_truth(t);
  EXPECT_NEAR(v.e_norm(), std::sqrt(2.0) * 0.03, 1e-12);
  dds::ParamEstimateMsg e;
  e.theta_hat = (ParamVec(3) << 3.0, 0.2, 0.05).finished();
  v.on_estimate(e);
  ASSERT_TRUE(v.theta_error());
  EXPECT_NEAR(*v.theta_error(), 0.2, 1e-12);
  dds::LinkStatsMsg l;
  l.link = "loop";
  l.latency_p50_us = 250;
  l.latency_p99_us = 1055;
  l.lost = 3;
  v.on_link_stats(l);
  dds::AdaptationStatusMsg st;
  st.alarms = 5;
  st.alarm_text = "drift";
  v.on_status(st);
  dds::HeartbeatMsg hb;
  hb.service = "plant";
  hb.state = dds::ServiceState::Running;
  v.on_heartbeat(hb);
  dds::ServiceStatsMsg ps;  // the typed counters: the plant's and the controller's sections
  ps.service = "plant";
  auto& p = ps.plant.emplace();
  p.hold_steps = 12;
  p.safe_hold_steps = 4;
  p.rejected.total = 2;
  v.on_stats(ps);
  dds::ServiceStatsMsg cs;
  cs.service = "controller";
  cs.controller.emplace().deadline_misses = 1;
  cs.controller->dds_deadline_missed = 2;
  v.on_stats(cs);
  const auto line = v.status_line();
  for (const char* part : {"t=   0.500 s", "|e|=0.0424", "loop p50/p99=250/1055 us", "lost=3", "alarms=0x5",
                           "hold/safe=12/4", "rejected=2", "misses=3", "plant:Running", "! drift"})
    EXPECT_NE(line.find(part), std::string::npos) << part << " not in: " << line;
}

TEST(TelemetryView, RecordsSamplesAsJsonObjects) {
  dds::TorqueCommandMsg c;
  c.seq = 7;
  c.state_seq = 6;
  c.tau = (Vec(2) << 1.5, -2.0).finished();
  c.law = "hold";
  const auto j = loop::to_json(c, "applied_torque");
  EXPECT_EQ(j["topic"], "applied_torque");
  EXPECT_EQ(j["state_seq"], 6);
  EXPECT_EQ(j["tau"][1], -2.0);
  EXPECT_EQ(j["law"], "hold");
  dds::HeartbeatMsg hb;
  hb.service = "controller";
  hb.state = dds::ServiceState::Failed;
  hb.experiment_id = 7;
  hb.experiment = "case2-lockstep";
  EXPECT_EQ(loop::to_json(hb)["state"], "Failed");
  EXPECT_EQ(loop::to_json(hb)["experiment_id"], 7);
  EXPECT_EQ(loop::to_json(hb)["experiment"], "case2-lockstep");
  // ServiceStats: the generated JSON, tagged with its topic; the absent sections are null.
  dds::ServiceStatsMsg st;
  st.service = "planner";
  st.rss_peak_kb = 2048;
  st.planner.emplace().rows_written = 3000;
  const auto js = loop::to_json(st);
  EXPECT_EQ(js["topic"], "service_stats");
  EXPECT_EQ(js["planner"]["rows_written"], 3000);
  EXPECT_EQ(js["rss_peak_kb"], 2048);
  EXPECT_TRUE(js["plant"].is_null());
  // One line per sample: no newline inside.
  EXPECT_EQ(j.dump().find('\n'), std::string::npos);
}

}  // namespace
}  // namespace dcalnet
