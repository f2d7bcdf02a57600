#pragma once
// McapRecorder: samples in, MCAP out, with the loss accounting `dcalnet record` reports. Pure (no
// DDS): the record command feeds it from a DdsTap, tests from hand-made samples.
//
// Threads: add() may be called from any thread (DDS listener threads); it copies the sample into
// a bounded queue (queue_capacity samples; beyond that a sample is dropped and counted — never
// silently). One writer thread turns the queue into MCAP messages and closes a chunk at least
// every flush_s seconds (so a SIGKILL loses at most that much), and on close() writes the loss
// report into the file's metadata ("dcalnet.recording") before the summary.
//
// Derived channel dcalnet/loop_latency: for each torque_command whose answered state was recorded,
// {state_seq, state_stamp_ns, command_stamp_ns, latency_us} — the per-step loop latency (command
// send stamp − state send stamp), so that it can be plotted over time.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "live/seq_tracker.hpp"
#include "mcap/mcap.hpp"

namespace dcalnet::web {

struct RecordTopic {
  std::string name;         ///< "dcalnet/joint_state"
  std::string type_name;    ///< schema name, e.g. "JointStateMsg"
  std::string schema;       ///< JSON Schema text
  std::string domain;       ///< "control" | "telemetry"
  std::string qos_profile;
  std::string seq_field;    ///< the writer's sequence field ("seq", "counter"; "" = none)
};

struct RecordSample {
  std::size_t topic = 0;         ///< index into the recorder's topics
  std::uint64_t receive_ns = 0;  ///< MCAP log_time
  std::uint64_t source_ns = 0;   ///< MCAP publish_time (the writer's source timestamp)
  std::string stream;            ///< writer id + instance key (for sequence tracking)
  /// The message: either its JSON text with the fields the accounting needs (the hot path: no
  /// tree per sample), or, when `text` is empty, a JSON value they are read from.
  std::string text;
  std::optional<std::uint64_t> seq;        ///< the writer's sequence field (with `text`)
  std::optional<std::uint64_t> state_seq;  ///< torque_command: the state it answers (with `text`)
  std::int64_t send_stamp_ns = 0;          ///< joint_state / torque_command write stamp (with `text`)
  nlohmann::json json;
};

struct RecorderOptions {
  std::filesystem::path out;
  mcap::Compression compression = mcap::Compression::None;
  double flush_s = 1.0;
  std::size_t queue_capacity = 1u << 20;  ///< samples (≈ 1 min of every 1 kHz topic)
  std::map<std::string, std::string> metadata;  ///< written as "dcalnet.source"
};

struct TopicReport {
  std::string name;
  std::uint64_t recorded = 0;  ///< MCAP messages written
  live::SeqCounts seq;         ///< against the writers' own sequence numbers
  std::uint64_t dds_sample_lost = 0;
  std::uint64_t queue_dropped = 0;
  bool has_seq = false;
  /// What the services say they wrote on the topic (the sum over every service process of its
  /// latest ServiceStats.published count; none if no service reported the topic), whether every
  /// one of those was the process's final count, and what that leaves missing here: published −
  /// distinct samples received (seq gaps included), and of those, the ones no seq gap shows
  /// (before the first or after the last sample received from a writer).
  std::optional<std::uint64_t> published;
  bool published_final = false;
  std::uint64_t missing = 0, missing_edges = 0;
  std::uint64_t distinct() const { return has_seq ? seq.received - seq.duplicates : recorded; }
};

class McapRecorder {
 public:
  McapRecorder(RecorderOptions o, std::vector<RecordTopic> topics);
  ~McapRecorder();  ///< close()
  /// Thread-safe; false if the queue was full (the sample is counted as dropped).
  bool add(RecordSample s);
  /// The DDS SampleLost count of a topic (the reader's own report), kept for the report.
  void set_dds_lost(std::size_t topic, std::uint64_t lost);
  /// Drains the queue, writes the report metadata and closes the file. Idempotent.
  void close();
  std::vector<TopicReport> report() const;
  nlohmann::json report_json() const;
  /// One line per topic, for the terminal.
  std::string report_text() const;
  std::uint64_t written() const { return written_; }
  const std::filesystem::path& path() const { return o_.out; }

 private:
  void run();
  void write_one(RecordSample& s);
  void on_service_stats(const nlohmann::json& m);
  void update_published();  ///< rep_[*].published/missing from lives_ (under m_)
  std::map<std::string, mcap::StringMap> final_metadata() const;

  RecorderOptions o_;
  std::vector<RecordTopic> topics_;
  mcap::Writer w_;
  std::vector<std::uint16_t> channels_;
  std::uint16_t latency_channel_ = 0;
  std::vector<std::uint32_t> next_seq_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<RecordSample> q_;
  bool closing_ = false, closed_ = false;
  std::vector<TopicReport> rep_;  ///< guarded by m_
  std::vector<live::SeqTracker> seq_;  ///< writer thread only, copied to rep_ under m_
  std::vector<std::pair<std::uint64_t, std::int64_t>> state_stamps_;  ///< by seq % size: recent joint_state seq, send stamp
  std::string latency_text_;  ///< the derived loop_latency message (reused)
  std::optional<std::size_t> joint_state_, torque_command_, service_stats_;
  // each service process's latest ServiceStats.published (writer thread; read under m_)
  struct Life {
    std::uint64_t seq = 0;
    bool final = false;
    std::map<std::string, std::uint64_t> published;
  };
  std::map<std::pair<std::string, std::int64_t>, Life> lives_;
  bool lives_changed_ = false;
  std::atomic<std::uint64_t> written_{0};
  std::thread thread_;
};

}  // namespace dcalnet::web
