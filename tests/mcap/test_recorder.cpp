// McapRecorder: every sample becomes one MCAP message, sequence gaps per writer stream are
// reported in the file's metadata, the derived loop latency pairs commands with their states, and
// a file cut after any flush still holds everything written before it.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "mcap/mcap.hpp"
#include "web/recorder.hpp"

namespace fs = std::filesystem;
using namespace dcalnet;
using nlohmann::json;

namespace {
fs::path tmp(const std::string& n) {
  fs::path d = fs::temp_directory_path() / ("dcalnet_test_recorder_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / n;
}
std::vector<web::RecordTopic> topics() {
  return {{"dcalnet/joint_state", "JointStateMsg", R"({"type":"object"})", "control", "control_state", "seq"},
          {"dcalnet/torque_command", "TorqueCommandMsg", R"({"type":"object"})", "control", "control_command", "seq"},
          {"dcalnet/adaptation_status", "AdaptationStatusMsg", R"({"type":"object"})", "telemetry", "status", ""}};
}
}  // namespace

// Both ways a sample comes in: a JSON value, or its text with the seq / stamp fields beside it
// (the record command's hot path, dds::append_json): the same file and the same report.
TEST(McapRecorder, OneMessagePerSampleGapsReportedLatencyDerived) {
 for (const bool as_text : {false, true}) {
  SCOPED_TRACE(as_text ? "text samples" : "json samples");
  const fs::path p = tmp(as_text ? "rec_text.mcap" : "rec.mcap");
  const auto sample = [&](std::size_t topic, std::uint64_t t, const char* stream, json j) {
    web::RecordSample r;
    r.topic = topic;
    r.receive_ns = r.source_ns = t;
    r.stream = stream;
    if (!as_text) {
      r.json = std::move(j);
      return r;
    }
    r.text = j.dump();
    if (j.contains("seq")) r.seq = j["seq"].get<std::uint64_t>();
    if (j.contains("state_seq")) r.state_seq = j["state_seq"].get<std::uint64_t>();
    r.send_stamp_ns = j.value("send_stamp_ns", std::int64_t{0});
    return r;
  };
  {
    web::McapRecorder rec({.out = p, .compression = mcap::Compression::Zstd, .flush_s = 0.05, .queue_capacity = 1u << 16, .metadata = {{"host", "test"}}}, topics());
    for (std::uint64_t k = 0; k < 1000; ++k) {
      if (k == 500 || k == 501) continue;  // two states the writer's sequence skips
      const std::int64_t stamp = 1'000'000'000 + static_cast<std::int64_t>(k) * 1'000'000;
      rec.add(sample(0, 1000 + k, "w1/0", {{"seq", k}, {"send_stamp_ns", stamp}}));
      rec.add(sample(1, 1000 + k, "w2/0", {{"seq", k}, {"state_seq", k}, {"send_stamp_ns", stamp + 300'000}}));
    }
    rec.add(sample(2, 3000, "w3/0", {{"t", 1.0}}));
    rec.set_dds_lost(0, 3);
    rec.close();
    const auto r = rec.report();
    EXPECT_EQ(r[0].recorded, 998u);
    EXPECT_EQ(r[0].seq.missing, 2u);
    EXPECT_EQ(r[1].seq.missing, 2u);
    EXPECT_EQ(r[0].dds_sample_lost, 3u);
    EXPECT_FALSE(r[2].has_seq);
    EXPECT_NE(rec.report_text().find("dcalnet/joint_state"), std::string::npos);
  }
  std::map<std::string, std::uint64_t> count;
  std::map<std::uint16_t, std::string> topic;
  double lat_max = 0, lat_min = 1e9;
  mcap::ReadHandlers h;
  h.on_channel = [&](const mcap::Channel& c) { topic[c.id] = c.topic; };
  h.on_message = [&](const mcap::Message& m) {
    ++count[topic[m.channel_id]];
    if (topic[m.channel_id] == "dcalnet/loop_latency") {
      const double us = json::parse(m.data).at("latency_us").get<double>();
      lat_max = std::max(lat_max, us);
      lat_min = std::min(lat_min, us);
    }
    return true;
  };
  const auto res = mcap::read_file(p, h);
  ASSERT_TRUE(res.complete()) << res.error;
  EXPECT_EQ(count["dcalnet/joint_state"], 998u);
  EXPECT_EQ(count["dcalnet/torque_command"], 998u);
  EXPECT_EQ(count["dcalnet/adaptation_status"], 1u);
  EXPECT_EQ(count["dcalnet/loop_latency"], 998u);  // every command whose state was recorded
  EXPECT_DOUBLE_EQ(lat_min, 300.0);               // the stamps differ by 0.3 ms
  EXPECT_DOUBLE_EQ(lat_max, 300.0);
  const auto& md = res.metadata.at("dcalnet.recording");
  EXPECT_EQ(md.at("dcalnet/joint_state.seq_gaps"), "2");
  EXPECT_EQ(md.at("dcalnet/joint_state.recorded"), "998");
  EXPECT_EQ(md.at("dcalnet/joint_state.dds_sample_lost"), "3");
  EXPECT_EQ(res.metadata.at("dcalnet.source").at("host"), "test");
 }
}

TEST(McapRecorder, WhatWasFlushedSurvivesAKill) {
  // The file as a SIGKILL would leave it: copied while the recorder is still open, after > 1 flush.
  const fs::path p = tmp("kill.mcap"), cut = tmp("kill_copy.mcap");
  web::McapRecorder rec({.out = p, .compression = mcap::Compression::None, .flush_s = 0.05, .queue_capacity = 1u << 16, .metadata = {}}, topics());
  for (std::uint64_t k = 0; k < 200; ++k) {
    web::RecordSample r;
    r.receive_ns = r.source_ns = 1000 + k;
    r.stream = "w";
    r.json = {{"seq", k}};
    rec.add(std::move(r));
  }
  // flush_s = 50 ms: within 2 s the writer thread has written a chunk holding all 200
  for (int i = 0; i < 200 && rec.written() < 200; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  fs::copy_file(p, cut, fs::copy_options::overwrite_existing);
  const auto r = mcap::read_file(cut);
  EXPECT_FALSE(r.complete());                         // never closed
  EXPECT_NE(r.error.find("never closed"), std::string::npos) << r.error;
  EXPECT_EQ(r.channel_messages.at(0), 200u);          // but every flushed message is there
  rec.close();
}

// The services' ServiceStats.published counts make the loss exact at the edges: the writer's
// sequence check cannot see samples lost before the first or after the last one received. Here
// the plant wrote 1000 joint states (its final stats say so); the recorder lost the first 5, the
// last 5 and #500 → missing 11, of which 10 at the edges and 1 as a seq gap. adaptation_status has
// no seq field: published 3 by the monitor, 2 received → missing 1. The plant's first stats sample
// (not final, 400) delivered after its final one changes nothing; the heartbeat's count is not
// compared (its Stopped beats follow the final stats). Exit 4 follows from missing > 0.
TEST(McapRecorder, MissingAgainstThePublishedCountsIncludesTheFirstAndLastSamples) {
  const fs::path p = tmp("edges.mcap");
  std::vector<web::RecordTopic> t = topics();
  t.push_back({"dcalnet/service_stats", "ServiceStatsMsg", R"({"type":"object"})", "telemetry", "status", "seq"});
  t.push_back({"dcalnet/heartbeat", "HeartbeatMsg", R"({"type":"object"})", "telemetry", "heartbeat", "counter"});
  web::McapRecorder rec({.out = p, .compression = mcap::Compression::None, .flush_s = 0.05, .queue_capacity = 1u << 16, .metadata = {}}, t);
  const auto add = [&](std::size_t topic, const std::string& stream, json j) {
    web::RecordSample r;
    r.topic = topic;
    r.receive_ns = r.source_ns = 1;
    r.stream = stream;
    r.json = std::move(j);
    rec.add(std::move(r));
  };
  const auto stats = [&](const std::string& svc, std::int64_t pid, std::uint64_t seq, bool final, json published) {
    add(3, svc, {{"service", svc}, {"pid", pid}, {"seq", seq}, {"final_sample", final}, {"published", std::move(published)}});
  };
  for (std::uint64_t k = 5; k < 995; ++k)
    if (k != 500) add(0, "plant/1", {{"seq", k}});
  for (std::uint64_t k = 0; k < 1000; ++k) add(1, "controller/1", {{"seq", k}, {"state_seq", k}});
  add(2, "monitor", {{"t", 1.0}});
  add(2, "monitor", {{"t", 2.0}});
  for (std::uint64_t k = 0; k < 3; ++k) add(4, "plant", {{"service", "plant"}, {"counter", k}});
  stats("plant", 11, 2, true, {{{"topic", "dcalnet/joint_state"}, {"samples", 1000}}, {{"topic", "dcalnet/heartbeat"}, {"samples", 9}}});
  stats("plant", 11, 1, false, {{{"topic", "dcalnet/joint_state"}, {"samples", 400}}});
  stats("controller", 12, 1, true, {{{"topic", "dcalnet/torque_command"}, {"samples", 1000}}});
  stats("monitor", 13, 1, true, {{{"topic", "dcalnet/adaptation_status"}, {"samples", 3}}});
  rec.close();
  const auto r = rec.report();
  ASSERT_TRUE(r[0].published);
  EXPECT_EQ(*r[0].published, 1000u);
  EXPECT_TRUE(r[0].published_final);
  EXPECT_EQ(r[0].seq.missing, 1u);      // #500, between samples received
  EXPECT_EQ(r[0].missing, 11u);         // + the first 5 and the last 5
  EXPECT_EQ(r[0].missing_edges, 10u);
  EXPECT_EQ(r[1].missing, 0u);          // every command received
  ASSERT_TRUE(r[2].published);
  EXPECT_EQ(r[2].missing, 1u);          // no seq field: published − recorded
  EXPECT_FALSE(r[4].published);         // heartbeat: not compared
  const auto md = mcap::read_file(p).metadata.at("dcalnet.recording");
  EXPECT_EQ(md.at("dcalnet/joint_state.published"), "1000");
  EXPECT_EQ(md.at("dcalnet/joint_state.missing"), "11");
  EXPECT_EQ(md.at("dcalnet/joint_state.missing_edges"), "10");
  EXPECT_EQ(md.at("dcalnet/adaptation_status.missing"), "1");
  EXPECT_NE(rec.report_text().find("published"), std::string::npos);
}
