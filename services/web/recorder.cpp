#include "web/recorder.hpp"

#include "dds/json.hpp"
#include "dds/json_text.hpp"

#include <chrono>
#include <cstdio>

namespace dcalnet::web {

using nlohmann::json;

namespace {
constexpr std::size_t kWakeAt = 4096;      // queued samples that wake the writer before its 20 ms
constexpr std::size_t kStateStamps = 8192;  // joint_state stamps kept to pair commands (8 s at 1 kHz)

const char* kLatencySchema = R"({"$schema":"https://json-schema.org/draft/2020-12/schema","title":"LoopLatency",)"
                             R"("description":"derived by the recorder: torque_command.send_stamp_ns - joint_state.send_stamp_ns of the state it answers",)"
                             R"("type":"object","additionalProperties":false,"required":["state_seq","state_stamp_ns","command_stamp_ns","latency_us"],)"
                             R"("properties":{"state_seq":{"type":"integer"},"state_stamp_ns":{"type":"integer"},)"
                             R"("command_stamp_ns":{"type":"integer"},"latency_us":{"type":"number"}}})";
}  // namespace

McapRecorder::McapRecorder(RecorderOptions o, std::vector<RecordTopic> topics)
    : o_(std::move(o)), topics_(std::move(topics)), w_(o_.out, {.profile = "", .library = "dcalnet record", .compression = o_.compression}) {
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    const auto& t = topics_[i];
    const auto s = w_.add_schema(t.type_name, "jsonschema", t.schema);
    channels_.push_back(w_.add_channel(s, t.name, "json", {{"domain", t.domain}, {"qos_profile", t.qos_profile}}));
    if (t.name == "dcalnet/joint_state") joint_state_ = i;
    if (t.name == "dcalnet/torque_command") torque_command_ = i;
    rep_.push_back({t.name, 0, {}, 0, 0, !t.seq_field.empty()});
  }
  seq_.resize(topics_.size());
  state_stamps_.assign(kStateStamps, {~std::uint64_t{0}, 0});
  next_seq_.assign(topics_.size() + 1, 0);
  if (joint_state_ && torque_command_) {
    const auto s = w_.add_schema("LoopLatency", "jsonschema", kLatencySchema);
    latency_channel_ = w_.add_channel(s, "dcalnet/loop_latency", "json", {{"derived", "true"}});
  }
  w_.add_metadata("dcalnet.source", mcap::StringMap(o_.metadata.begin(), o_.metadata.end()));
  w_.flush();
  thread_ = std::thread([this] { run(); });
}

McapRecorder::~McapRecorder() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: closing the recording failed: %s\n", o_.out.c_str(), e.what());
  }
}

bool McapRecorder::add(RecordSample s) {
  std::lock_guard lk(m_);
  if (closing_) return false;
  if (q_.size() >= o_.queue_capacity) {
    ++rep_.at(s.topic).queue_dropped;
    return false;
  }
  q_.push_back(std::move(s));
  // The writer wakes every 20 ms by itself: waking it per sample cost a context switch per
  // sample (the recorder's largest CPU item, perf); only a filling queue wakes it early.
  if (q_.size() == kWakeAt) cv_.notify_one();
  return true;
}

void McapRecorder::set_dds_lost(std::size_t topic, std::uint64_t lost) {
  std::lock_guard lk(m_);
  rep_.at(topic).dds_sample_lost = lost;
}

void McapRecorder::write_one(RecordSample& s) {
  const RecordTopic& t = topics_.at(s.topic);
  // (plain values, not optionals: GCC 12 -O3 misreads an optional copied here as uninitialized)
  bool has_seq = s.seq.has_value(), has_state_seq = s.state_seq.has_value();
  std::uint64_t seq = s.seq.value_or(0), state_seq = s.state_seq.value_or(0);
  std::int64_t stamp = s.send_stamp_ns;
  if (s.text.empty()) {  // a JSON value: its text and fields from it
    s.text = s.json.dump();
    has_seq = has_state_seq = false;
    if (!t.seq_field.empty())
      if (const auto it = s.json.find(t.seq_field); it != s.json.end() && it->is_number_unsigned())
        has_seq = true, seq = it->get<std::uint64_t>();
    if (const auto ss = s.json.find("state_seq"); ss != s.json.end() && ss->is_number_unsigned())
      has_state_seq = true, state_seq = ss->get<std::uint64_t>();
    stamp = s.json.is_object() ? s.json.value("send_stamp_ns", std::int64_t{0}) : 0;
  } else if (t.seq_field.empty()) {
    has_seq = false;
  }
  w_.write(channels_[s.topic], next_seq_[s.topic]++, s.receive_ns, s.source_ns, s.text);
  ++written_;
  if (has_seq) seq_[s.topic].add(s.stream, seq);
  // derived per-step loop latency
  if (latency_channel_ && joint_state_ && s.topic == *joint_state_ && has_seq) {
    state_stamps_[seq % kStateStamps] = {seq, stamp};
  } else if (latency_channel_ && torque_command_ && s.topic == *torque_command_ && has_state_seq) {
    const auto& [st_seq, st_stamp] = state_stamps_[state_seq % kStateStamps];
    const std::int64_t cmd = stamp;
    if (st_seq == state_seq && st_stamp != 0 && cmd != 0) {
      latency_text_.clear();
      latency_text_ += "{\"command_stamp_ns\":" + std::to_string(cmd) + ",\"latency_us\":";
      dds::json_text::append_number(latency_text_, static_cast<double>(cmd - st_stamp) * 1e-3);
      latency_text_ += ",\"state_seq\":" + std::to_string(st_seq) + ",\"state_stamp_ns\":" + std::to_string(st_stamp) + "}";
      w_.write(latency_channel_, next_seq_.back()++, s.receive_ns, s.source_ns, latency_text_);
    }
  }
}

void McapRecorder::run() {
  using clock = std::chrono::steady_clock;
  auto last_flush = clock::now();
  const auto every = std::chrono::duration<double>(o_.flush_s);
  std::deque<RecordSample> batch;
  while (true) {
    bool done = false;
    {
      std::unique_lock lk(m_);
      cv_.wait_for(lk, std::chrono::milliseconds(20), [&] { return q_.size() >= kWakeAt || closing_; });
      batch.swap(q_);
      done = closing_ && batch.empty();
    }
    for (auto& s : batch) write_one(s);
    {
      std::lock_guard lk(m_);
      for (std::size_t i = 0; i < seq_.size(); ++i) rep_[i].seq = seq_[i].counts();
      for (const auto& s : batch) ++rep_[s.topic].recorded;
    }
    batch.clear();
    if (done) break;
    if (clock::now() - last_flush >= every) {
      w_.flush();
      last_flush = clock::now();
    }
  }
}

void McapRecorder::close() {
  {
    std::lock_guard lk(m_);
    if (closed_) return;
    closing_ = true;
    cv_.notify_one();
  }
  if (thread_.joinable()) thread_.join();
  w_.close(final_metadata());
  std::lock_guard lk(m_);
  closed_ = true;
}

std::vector<TopicReport> McapRecorder::report() const {
  std::lock_guard lk(m_);
  return rep_;
}

json McapRecorder::report_json() const {
  json j = json::object();
  for (const auto& r : report()) {
    json t = {{"recorded", r.recorded}, {"dds_sample_lost", r.dds_sample_lost}, {"queue_dropped", r.queue_dropped}};
    if (r.has_seq)
      t.update({{"received", r.seq.received}, {"seq_gaps", r.seq.missing}, {"duplicates", r.seq.duplicates},
                {"late", r.seq.late}, {"writers", r.seq.streams}});
    j[r.name] = t;
  }
  return j;
}

std::string McapRecorder::report_text() const {
  std::string s;
  char line[256];
  std::snprintf(line, sizeof line, "%-34s %10s %10s %10s %8s %8s\n", "topic", "recorded", "seq gaps", "dds lost", "dropped", "writers");
  s += line;
  for (const auto& r : report()) {
    std::snprintf(line, sizeof line, "%-34s %10llu %10s %10llu %8llu %8s\n", r.name.c_str(), static_cast<unsigned long long>(r.recorded),
                  r.has_seq ? std::to_string(r.seq.missing).c_str() : "-", static_cast<unsigned long long>(r.dds_sample_lost),
                  static_cast<unsigned long long>(r.queue_dropped), r.has_seq ? std::to_string(r.seq.streams).c_str() : "-");
    s += line;
  }
  return s;
}

std::map<std::string, mcap::StringMap> McapRecorder::final_metadata() const {
  mcap::StringMap m;
  const json rep = report_json();  // (items() of a temporary would dangle)
  for (const auto& [topic, v] : rep.items())
    for (const auto& [k, x] : v.items()) m[topic + "." + k] = x.dump();
  return {{"dcalnet.recording", m}};
}

}  // namespace dcalnet::web
