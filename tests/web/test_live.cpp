// Decimation keeps extremes, rings stay bounded, RunView rebuilds what the page shows, the
// Foxglove frames are byte-exact, and the server refuses what it must refuse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "live/decimator.hpp"
#include "live/receive_pacer.hpp"
#include "live/ring.hpp"
#include "live/run_view.hpp"
#include "web/foxglove.hpp"
#include "web/web_server.hpp"

using namespace dcalnet;
using nlohmann::json;

TEST(Ring, KeepsTheNewestCapacityAndCountsOverwrites) {
  live::RingBuffer<int> r(3);
  for (int i = 0; i < 10; ++i) r.push(i);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], 7);
  EXPECT_EQ(r.back(), 9);
  EXPECT_EQ(r.overwritten(), 7u);
  EXPECT_THROW(live::RingBuffer<int>(0), std::invalid_argument);
}

TEST(Decimator, OneSampleSpikeSurvivesAndBucketsHoldExtremesInOrder) {
  live::MinMaxDecimator d(0.01);
  std::vector<live::Bucket> out;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  double true_max = -1e9, true_min = 1e9;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * 1e-3;
    const double v = k == 4321 ? 100.0 : (k == 777 ? -50.0 : noise(rng));
    true_max = std::max(true_max, v);
    true_min = std::min(true_min, v);
    if (auto b = d.add(t, v)) out.push_back(*b);
  }
  if (auto b = d.close()) out.push_back(*b);
  ASSERT_EQ(out.size(), 1000u);  // 10 s in 10 ms buckets
  double mx = -1e9, mn = 1e9;
  std::uint64_t n = 0;
  for (const auto& b : out) {
    mx = std::max(mx, b.v_max);
    mn = std::min(mn, b.v_min);
    n += b.n;
    EXPECT_GE(b.t_min, b.t0 - 1e-12);
    EXPECT_LT(b.t_max, b.t0 + 0.01 + 1e-12);
  }
  EXPECT_EQ(mx, true_max);
  EXPECT_EQ(mn, true_min);
  EXPECT_EQ(n, 10000u);
  EXPECT_NEAR(out[432].t_max, 4.321, 1e-12);
  // coarser again (what a long window gets): the extremes are still there
  for (double w : {0.1, 1.0, 3.7}) {
    const auto c = live::rebucket(out, w);
    double cmx = -1e9;
    for (const auto& b : c) cmx = std::max(cmx, b.v_max);
    EXPECT_EQ(cmx, 100.0) << w;
    EXPECT_LE(c.size(), static_cast<std::size_t>(std::ceil(10.0 / w)) + 1);
  }
}

TEST(Decimator, NonFiniteSamplesAreCountedNotExtremes) {
  live::MinMaxDecimator d(1.0);
  d.add(0.1, 1.0);
  d.add(0.2, std::nan(""));
  d.add(0.3, -2.0);
  const auto b = d.close();
  ASSERT_TRUE(b);
  EXPECT_EQ(b->n, 3u);
  EXPECT_EQ(b->n_finite, 2u);
  EXPECT_EQ(b->v_max, 1.0);
  EXPECT_EQ(b->v_min, -2.0);
}

TEST(SeriesStore, MemoryIsFixedAndWindowsAreBounded) {
  live::SeriesStore st;
  const auto a = st.series({"a", "g", "a", ""});
  const std::size_t bytes0 = st.memory_bytes();
  for (int k = 0; k < 200000; ++k) st.add(a, k * 1e-3, std::sin(k * 1e-3) + (k == 150000 ? 9.0 : 0.0));  // 200 s
  st.close_open();
  st.take_new();
  // fixed rings; only the pending list (≤ pending_capacity buckets) may have grown
  EXPECT_LE(st.memory_bytes(), bytes0 + st.options().pending_capacity * sizeof(live::Bucket));
  // last 10 s: from the fine ring, ≤ 500 buckets asked
  const auto w = st.window(a, 190.0, 200.0, 500);
  ASSERT_FALSE(w.empty());
  EXPECT_LE(w.size(), 500u);
  EXPECT_GE(w.front().t0, 190.0 - 1e-9);
  // the whole run: fine ring no longer covers t = 0 (60 s kept), the coarse one does; the spike at 150 s is kept
  const auto all = st.window(a, 0.0, 200.0, 1000);
  ASSERT_FALSE(all.empty());
  EXPECT_LE(all.size(), 1000u);
  EXPECT_LE(all.front().t0, 1.0);
  double mx = -1e9;
  for (const auto& b : all) mx = std::max(mx, b.v_max);
  EXPECT_NEAR(mx, std::sin(150.0) + 9.0, 1e-12);
}

namespace {
json state_msg(std::uint64_t k, double t) {
  return {{"robot_id", 0}, {"seq", k}, {"plant_time", t}, {"send_stamp_ns", 1'000'000'000 + static_cast<std::int64_t>(k) * 1'000'000},
          {"q", {0.1 * t, 0.2 * t}}, {"qd", {0.1, 0.2}}};
}
}  // namespace

TEST(RunView, ErrorsFromTheTableLatencyFromStampsAlarmsLogged) {
  live::RunView v;
  // table: x_d = 0, ẋ_d = 0 for 100 rows
  v.on_sample("dcalnet/dcal_table", {{"table_id", 1}, {"first_row", 0}, {"total_rows", 100}, {"n", 2}, {"row_period", 1e-3},
                                     {"xd", std::vector<double>(200, 0.0)}, {"vd", std::vector<double>(200, 0.0)}}, 0.0);
  for (std::uint64_t k = 0; k < 100; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    v.on_sample("dcalnet/joint_state", state_msg(k, t), 0.0);
    v.on_sample("dcalnet/plant_truth", {{"robot_id", 0}, {"seq", k}, {"t", t}, {"theta", {1.0, 2.0, 3.0}}, {"payload_mass", 0.5},
                                        {"q", {0.1 * t, 0.2 * t}}, {"qd", {0.1, 0.2}}}, 0.0);
    v.on_sample("dcalnet/torque_command", {{"seq", k}, {"state_seq", k}, {"send_stamp_ns", 1'000'000'000 + static_cast<std::int64_t>(k) * 1'000'000 + 250'000},
                                           {"tau", {1.0, 2.0}}, {"law", "dcal"}}, 0.0);
  }
  v.on_sample("dcalnet/adaptation_status", {{"t", 0.05}, {"lyapunov_v", 1.0}, {"theta_error_norm", 0.5}, {"pe_index", 0.1}, {"drift", 0.0},
                                            {"alarms", 1}, {"alarm_text", "drift"}}, 0.0);
  v.on_sample("dcalnet/heartbeat", {{"service", "plant"}, {"pid", 7}, {"state", 2}, {"t", 0.1}, {"counter", 3},
                                    {"detail", R"({"commands_lost":4})"}}, 1.0);
  const json s = v.state();
  EXPECT_DOUBLE_EQ(s["last"]["e"][1].get<double>(), 0.2 * 0.099);  // e = q − q_d with q_d = 0
  EXPECT_EQ(s["samples"]["dcalnet/joint_state"], 100);
  EXPECT_EQ(s["samples"]["dcalnet/plant_truth"], 100);
  EXPECT_NEAR(s["latency"]["p50_us"].get<double>(), 250.0, 1e-6);    // 0.25 ms between stamps
  EXPECT_EQ(s["latency"]["n"], 100);
  EXPECT_EQ(s["alarms"]["mask"], 1);
  EXPECT_EQ(s["alarms"]["log"].size(), 1u);
  EXPECT_EQ(s["services"]["plant"]["state"], "Running");  // numeric enum read as its name
  EXPECT_EQ(s["services"]["plant"]["counters"]["commands_lost"], 4);
  // malformed samples are counted, never thrown
  v.on_sample("dcalnet/joint_state", {{"seq", "x"}}, 0.0);
  v.on_sample("dcalnet/param_estimate", json::array(), 0.0);
  EXPECT_EQ(v.malformed().at("dcalnet/joint_state"), 1u);
  EXPECT_EQ(v.malformed().at("dcalnet/param_estimate"), 1u);
}

// e and e_v come from the plant's true state (plant_truth), as timeseries.csv and the paper's
// figures define them, not from joint_state, whose q carries case ii's measurement disturbance
// d_p = 0.5 sin(2π·10 t) rad (deploy/scenarios/case2.yaml) — the ±0.5 rad band the panel showed.
// The table arrives in chunks of 1000 rows (the planner's streamed window), the second chunk only
// after the first states of its rows: those states get no error point, never a misaligned one.
TEST(RunView, ErrorsAreOfTheTrueStateAgainstTheTableRowOfItsTime) {
  live::RunView v;
  const double dt = 1e-3;
  const auto xd = [](double t) { return std::vector<double>{0.3 * t, -0.2 * t}; };  // q_d(t)
  const auto vd = [](double) { return std::vector<double>{0.3, -0.2}; };
  const auto chunk = [&](std::uint64_t first, std::uint64_t rows) {
    std::vector<double> x, xv;
    for (std::uint64_t r = first; r < first + rows; ++r) {
      const double t = static_cast<double>(r) * dt;
      for (double a : xd(t)) x.push_back(a);
      for (double a : vd(t)) xv.push_back(a);
    }
    v.on_sample("dcalnet/dcal_table", {{"table_id", 7}, {"first_row", first}, {"total_rows", 2000}, {"n", 2}, {"row_period", dt},
                                       {"row_count", rows}, {"xd", x}, {"vd", xv}}, 0.0);
  };
  chunk(0, 1000);
  double max_e_err = 0.0, max_ev_err = 0.0;
  std::size_t points = 0;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    if (k == 1100) chunk(1000, 1000);  // rows 1000.. arrive late
    const double t = static_cast<double>(k) * dt;
    const std::vector<double> q{0.3 * t + 0.01 * std::sin(t), -0.2 * t + 0.02}, qd{0.3 + 0.01 * std::cos(t), -0.2};
    const double dp = 0.5 * std::sin(2.0 * std::numbers::pi * 10.0 * t), dv = 1.0 * std::sin(2.0 * std::numbers::pi * 15.0 * t);
    v.on_sample("dcalnet/joint_state", {{"robot_id", 0}, {"seq", k}, {"plant_time", t}, {"send_stamp_ns", 0},
                                        {"q", {q[0] + dp, q[1] + dp}}, {"qd", {qd[0] + dv, qd[1] + dv}}}, 0.0);
    v.on_sample("dcalnet/plant_truth", {{"robot_id", 0}, {"seq", k}, {"t", t}, {"theta", {1.0, 2.0, 3.0}}, {"payload_mass", 0.0},
                                        {"q", q}, {"qd", qd}}, 0.0);
    if (k < 1000 || k >= 1100) {
      const json last = v.state()["last"];
      ASSERT_TRUE(last.contains("e")) << k;
      max_e_err = std::max({max_e_err, std::abs(last["e"][0].get<double>() - (q[0] - xd(t)[0])),
                            std::abs(last["e"][1].get<double>() - (q[1] - xd(t)[1]))});
      max_ev_err = std::max({max_ev_err, std::abs(last["ev"][0].get<double>() - (qd[0] - vd(t)[0])),
                             std::abs(last["ev"][1].get<double>() - (qd[1] - vd(t)[1]))});
    }
  }
  // the same doubles subtracted as the test: equal up to the table's t·0.3 rounding (1e-15)
  EXPECT_LT(max_e_err, 1e-12);
  EXPECT_LT(max_ev_err, 1e-12);
  // the e series: every point inside the true error's range (|e| ≤ 0.01 rad for joint 1), none in
  // the ±0.5 rad band of the measured q; 1900 points (the 100 states before their rows arrived
  // have none)
  for (std::size_t id = 0; id < v.store().size(); ++id) {
    const auto& info = v.store().info(id);
    if (info.name != "e1") continue;
    // the store's buckets (min/max per 10 ms: the extremes of what was added)
    for (const live::Bucket& b : v.store().window(id, 0.0, 10.0, 100000)) {
      EXPECT_LE(std::max(std::abs(b.v_min), std::abs(b.v_max)), 0.01 + 1e-12);
      points += b.n;
    }
  }
  EXPECT_LE(points, 1900u);
  EXPECT_GE(points, 1890u);  // all but the newest 10 ms bucket (still open: 10 samples at most)
}

// Saturation from applied_torque at the scenario's limit (the plant clamps to exactly ±limit):
// 30 steps with joint 1 at +10 N·m and 10 with joint 2 at −5 N·m of 100 → 40 steps, 0.04 s.
// ServiceStats: the publishing service's section, flattened, with its memory, on the page.
TEST(RunView, SaturatedTimeAtTheLimitAndServiceStatsCounters) {
  live::RunView v;
  v.set_torque_limit({10.0, 5.0}, 1e-3);
  for (std::uint64_t k = 0; k < 100; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    v.on_sample("dcalnet/joint_state", state_msg(k, t), 0.0);
    const std::vector<double> tau{k < 30 ? 10.0 : 3.0, k >= 90 ? -5.0 : 4.999};
    v.on_sample("dcalnet/applied_torque", {{"robot_id", 0}, {"seq", k}, {"state_seq", k}, {"send_stamp_ns", 0}, {"tau", tau}, {"law", "dcal"}}, 0.0);
  }
  v.on_sample("dcalnet/service_stats", {{"service", "plant"}, {"seq", 3}, {"t", 0.1}, {"rss_kb", 1000}, {"rss_peak_kb", 1200},
                                        {"controller", nullptr}, {"planner", nullptr},
                                        {"plant", {{"steps_done", 100}, {"rejected", {{"total", 2}, {"stale", 1}}}}}}, 0.0);
  const json s = v.state();
  EXPECT_EQ(s["saturation"]["steps"], 40);
  EXPECT_EQ(s["saturation"]["applied_steps"], 100);
  EXPECT_NEAR(s["saturation"]["time_s"].get<double>(), 0.040, 1e-12);
  EXPECT_NEAR(s["saturation"]["fraction"].get<double>(), 0.4, 1e-12);
  const json& c = s["services"]["plant"]["counters"];
  EXPECT_EQ(c["steps_done"], 100);
  EXPECT_EQ(c["rejected.total"], 2);
  EXPECT_EQ(c["rss_kb"], 1000);
  // no limit: nothing claimed
  live::RunView none;
  EXPECT_TRUE(none.state()["saturation"].is_null());
}

TEST(RunView, PlantTimeGoingBackIsANewRun) {
  live::RunView v;
  for (std::uint64_t k = 0; k < 3000; ++k) v.on_sample("dcalnet/joint_state", state_msg(k, static_cast<double>(k) * 1e-3), 0.0);
  v.on_sample("dcalnet/joint_state", state_msg(0, 0.0), 0.0);
  EXPECT_EQ(v.runs(), 1u);
  EXPECT_LT(v.store().latest_t(), 0.5);
}

// In lockstep the telemetry lags the plant's joint_state by up to ~1 s (the plant runs ahead of
// the monitor's rows by the truth history less two status periods); here 1.5 s, more than the
// 1 s step back that marks a new run. One run must stay one run (the page's saturated count and
// series are not wiped mid-run), and a real restart, seen first on joint_state and 1.5 s later
// on plant_truth, is exactly one new run.
TEST(RunView, TelemetryLaggingTheStateIsNotANewRunAndARestartCountsOnce) {
  live::RunView v;
  const auto truth = [](std::uint64_t k, double t) {
    return json{{"robot_id", 0}, {"seq", k}, {"t", t}, {"theta", {1.0, 2.0, 3.0}}, {"payload_mass", 0.5}, {"q", {0.0, 0.0}}, {"qd", {0.0, 0.0}}};
  };
  constexpr std::uint64_t kLag = 1500;  // steps of 1 ms
  const auto run = [&](std::uint64_t steps) {
    for (std::uint64_t k = 0; k < steps + kLag; ++k) {
      if (k < steps) v.on_sample("dcalnet/joint_state", state_msg(k, static_cast<double>(k) * 1e-3), 0.0);
      if (k >= kLag) v.on_sample("dcalnet/plant_truth", truth(k - kLag, static_cast<double>(k - kLag) * 1e-3), 0.0);
    }
  };
  run(5000);
  EXPECT_EQ(v.runs(), 0u);
  EXPECT_NEAR(v.state()["t"].get<double>(), 4.999, 1e-9);
  run(3000);
  EXPECT_EQ(v.runs(), 1u);
  EXPECT_NEAR(v.state()["t"].get<double>(), 2.999, 1e-9);
  EXPECT_EQ(v.state()["runs"], 1);
}

TEST(Foxglove, MessageDataFrameIsLittleEndianOpcode1) {
  const std::string f = web::foxglove::message_data(0x01020304u, 0x1122334455667788ull, "{}");
  ASSERT_EQ(f.size(), 1u + 4u + 8u + 2u);
  EXPECT_EQ(f[0], '\x01');
  EXPECT_EQ(f[1], '\x04');
  EXPECT_EQ(f[4], '\x01');
  EXPECT_EQ(f[5], '\x88');
  EXPECT_EQ(f[12], '\x11');
  EXPECT_EQ(f.substr(13), "{}");
}

TEST(Foxglove, AdvertiseCarriesJsonSchemaAndClientOpsParse) {
  const json a = json::parse(web::foxglove::advertise({{3, {"dcalnet/joint_state", "dcalnet.msg.JointState", R"({"type":"object"})", "control"}}}));
  EXPECT_EQ(a["op"], "advertise");
  EXPECT_EQ(a["channels"][0]["id"], 3);
  EXPECT_EQ(a["channels"][0]["encoding"], "json");
  EXPECT_EQ(a["channels"][0]["schemaEncoding"], "jsonschema");
  const auto s = web::foxglove::parse_client(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":4}]})");
  ASSERT_TRUE(s.subscribe);
  EXPECT_EQ(s.subscribe->subs.size(), 2u);
  const auto u = web::foxglove::parse_client(R"({"op":"unsubscribe","subscriptionIds":[1]})");
  ASSERT_TRUE(u.unsubscribe);
  EXPECT_NE(web::foxglove::parse_client(R"({"op":"advertise","channels":[]})").error.find("read-only"), std::string::npos);
  EXPECT_NE(web::foxglove::parse_client("nonsense").error.find("JSON"), std::string::npos);
  EXPECT_NE(web::foxglove::parse_client(R"({"op":"subscribe"})").error.find("malformed"), std::string::npos);
}

TEST(WebServer, EndpointsParseAndRemoteBindNeedsTheFlag) {
  EXPECT_EQ(web::parse_endpoint("127.0.0.1:8080", "--http").port, 8080);
  EXPECT_EQ(web::parse_endpoint(":9", "--http").host, "127.0.0.1");
  EXPECT_EQ(web::parse_endpoint("0", "--http").port, 0);
  EXPECT_THROW(web::parse_endpoint("localhost:80", "--http"), std::invalid_argument);
  EXPECT_THROW(web::parse_endpoint("127.0.0.1:99999", "--http"), std::invalid_argument);
  try {
    web::parse_endpoint("127.0.0.1:x", "--http");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--http = '127.0.0.1:x'"), std::string::npos);
  }
  web::ServerOptions o;
  o.http = web::parse_endpoint("0.0.0.0:0", "--http");
  o.foxglove.reset();
  EXPECT_THROW(web::WebServer{o}, std::invalid_argument);
  EXPECT_TRUE(web::is_loopback("127.0.0.1"));
  EXPECT_FALSE(web::is_loopback("0.0.0.0"));
}

#include "live/seq_tracker.hpp"

TEST(SeqTracker, GapsLateArrivalsDuplicatesPerStream) {
  live::SeqTracker t;
  for (std::uint64_t k : {0, 1, 2, 5, 6, 3, 6}) t.add("w1", k);  // 4 never comes; 3 late; 6 twice
  for (std::uint64_t k : {10, 11, 13}) t.add("w2", k);            // a second writer: 12 missing
  const auto c = t.counts();
  EXPECT_EQ(c.received, 10u);
  EXPECT_EQ(c.missing, 2u);
  EXPECT_EQ(c.late, 1u);
  EXPECT_EQ(c.duplicates, 1u);
  EXPECT_EQ(c.streams, 2u);
}

// The tap's receive pacing (web::DdsTap, live::ReceivePacer): a receive thread fed a datagram every
// 200 µs (5 000 samples/s: the five 1 kHz topics of a run) wakes once per pace period, not once
// per sample, and the backlog it leaves in the socket buffer stays one period's worth.
TEST(ReceivePacer, OneWakeUpPerPeriodAndABacklogOfOnePeriod) {
  constexpr std::int64_t kPace = 20'000'000, kEvery = 200'000, kHandle = 5'000;  // ns
  for (const std::int64_t pace : {std::int64_t{0}, kPace}) {
    live::ReceivePacer p(pace);
    std::int64_t now = -1, wakeups = 0;  // (idle before the first)
    std::size_t max_backlog = 0;
    const std::int64_t n = 5000;  // 1 s of samples
    for (std::int64_t k = 0; k < n; ++k) {
      const std::int64_t arrival = k * kEvery;
      if (arrival > now) now = arrival, ++wakeups;  // the thread blocked until it came
      // datagrams already in the buffer while this one is handled
      max_backlog = std::max<std::size_t>(max_backlog, static_cast<std::size_t>((now - arrival) / kEvery + 1));
      const std::int64_t start = now;
      now += kHandle;
      const std::int64_t sleep = p.after(start, now, now - arrival);
      if (sleep > 0) now += sleep, ++wakeups;  // the sleep ends in a wake-up too
    }
    if (pace == 0) {
      EXPECT_EQ(wakeups, n) << "unpaced: one wake-up per sample";
      EXPECT_EQ(p.sleeps(), 0u);
    } else {
      // per period: the sleep's end, and the next one or two arrivals once the backlog is read
      // (the first may come less than kIdleGap after it: no sleep yet)
      // (+kBusy + 3: the samples before the thread is seen busy, and the last period)
      EXPECT_LE(wakeups, 3 * (n * kEvery / kPace) + static_cast<std::int64_t>(live::ReceivePacer::kBusy) + 3);
      // a period is the sleep + reading its backlog (~0.5 ms) + up to two arrival intervals
      EXPECT_GE(p.sleeps(), static_cast<std::uint64_t>(n * kEvery / (kPace + 5 * kEvery)));
      // the backlog never exceeds one period's arrivals (+1: the one being handled)
      EXPECT_LE(max_backlog, static_cast<std::size_t>(kPace / kEvery + 1));
    }
  }
}

TEST(ReceivePacer, OnlyABusyThreadSleepsASampleThatWaitedStartsNoSleepClockSkewIsIgnored) {
  constexpr std::int64_t kPace = 10'000'000;
  live::ReceivePacer p(kPace);
  std::int64_t t = 0;
  const auto fresh = [&](std::int64_t age) {  // a sample after an idle gap of 1 ms
    t += 1'000'000;
    const std::int64_t start = t;
    t += 1000;
    return p.after(start, t, age);
  };
  const auto queued = [&](std::int64_t age) {  // a sample read right after the previous one
    const std::int64_t start = t + 1000;
    t = start + 1000;
    return p.after(start, t, age);
  };
  // fewer than kBusy samples in a pace period: not busy (the end of a run is read at once)
  for (std::uint64_t i = 1; i < live::ReceivePacer::kBusy; ++i) EXPECT_EQ(fresh(0), 0) << i;
  EXPECT_EQ(fresh(0), kPace) << "kBusy samples within one pace period: busy, sleep";
  t += kPace;
  for (int i = 0; i < 6; ++i) EXPECT_EQ(queued(9'000'000), 0) << "the backlog is read without sleeping";
  EXPECT_EQ(fresh(5'000'000), 0) << "5 ms old (> kBacklogAge): behind, catch up first";
  EXPECT_EQ(fresh(100'000), kPace) << "fresh, busy (the last kBusy samples within a pace period)";
  t += kPace;
  for (int i = 0; i < 6; ++i) EXPECT_EQ(queued(0), 0);
  EXPECT_EQ(fresh(3'000'000'000), kPace) << "a clock 3 s apart (another host): the age says nothing";
  t += kPace;
  EXPECT_EQ(queued(0), 0);
  EXPECT_EQ(fresh(0), 0) << "one sample queued during the last sleep: no longer busy";
  EXPECT_EQ(p.sleeps(), 3u);
  // a quiet thread (a sample every 20 ms, e.g. status topics after the run) never sleeps
  live::ReceivePacer q(kPace);
  for (std::int64_t k = 0; k < 100; ++k) EXPECT_EQ(q.after(k * 20'000'000, k * 20'000'000 + 1000, 0), 0);
}
