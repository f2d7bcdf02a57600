#include "web/dds_tap.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "dds/transport.hpp"

namespace dcalnet::web {

std::filesystem::path default_deploy_dir() {
  if (const char* d = std::getenv("DCALNET_DEPLOY_DIR"); d && *d) return d;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "deploy";
  return (exe.parent_path() / ".." / ".." / "deploy").lexically_normal();
}

dds::QosProfile tap_qos(const dds::TopicInfo& topic, const std::filesystem::path& qos_file) {
  dds::QosProfile q = dds::load_qos_profile(qos_file, std::string(topic.qos_profile));
  q.history = dds::QosProfile::History::KeepAll;
  q.deadline_s = 0.0;
  q.liveliness = dds::QosProfile::Liveliness::Automatic;
  q.liveliness_lease_s = 0.0;
  q.max_samples = q.max_instances = q.max_samples_per_instance = -1;
  return q;
}

namespace {
std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::int64_t system_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

DdsTap::DdsTap(const TapOptions& o, Handler on_sample) : o_(o) {
  for (const auto& d : o_.domains)
    if (d != "control" && d != "telemetry")
      throw std::invalid_argument("--domains: '" + d + "' is not a domain (expected control and/or telemetry)");
  for (const auto& t : o_.topics)
    if (!dds::find_topic(t)) throw std::invalid_argument("topic '" + t + "' is not in the topic table (dcalnet topic list)");
  dds::TransportConfig transport = dds::load_transport(o_.transport_file);
  transport.socket_receive_buffer_bytes = o_.socket_receive_buffer_bytes;
  if (o_.socket_receive_buffer_bytes > 0) {
    long rmem_max = -1;
    if (std::ifstream f("/proc/sys/net/core/rmem_max"); f >> rmem_max && rmem_max < o_.socket_receive_buffer_bytes)
      spdlog::warn("net.core.rmem_max = {} caps the socket receive buffers below the {} bytes asked for: a burst may "
                   "overflow them (the recorder then reports the gaps); raise it with sysctl to record losslessly",
                   rmem_max, o_.socket_receive_buffer_bytes);
  }
  const auto config = [&](const dds::SecurityConfig& sec) {
    dds::ParticipantConfig c;
    c.transport = transport;
    c.security = sec;
    return c;
  };
  if (o_.domains.count("control"))
    control_ = dds::Participant::create_with(o_.backend, o_.control_domain, config(o_.control_security));
  if (o_.domains.count("telemetry"))
    telemetry_ = dds::Participant::create_with(o_.backend, o_.telemetry_domain, config(o_.telemetry_security));
  if (!(o_.receive_pace_s >= 0.0 && o_.receive_pace_s <= 0.1))
    throw std::invalid_argument("receive pace " + std::to_string(o_.receive_pace_s) + " s: expected 0 (off) to 0.1 s");
  auto shared = std::make_shared<Handler>(std::move(on_sample));
  const auto pace_ns = static_cast<std::int64_t>(o_.receive_pace_s * 1e9);
  for (const dds::TopicInfo& t : dds::all_topics()) {
    if (!o_.topics.empty() && !o_.topics.count(std::string(t.name))) continue;
    dds::Participant* p = t.domain == dds::DomainRole::Control ? control_.get() : telemetry_.get();
    if (!p) continue;
    auto e = std::make_unique<Entry>();
    e->topic = &t;
    e->reader = p->create_any_reader(t, tap_qos(t, o_.qos_file));
    Entry* raw = e.get();
    e->reader->on_event([raw](const dds::Event& ev) {
      if (ev.kind == dds::Event::Kind::SampleLost) raw->lost = static_cast<std::uint64_t>(ev.count);
      if (ev.kind == dds::Event::Kind::RequestedIncompatibleQos) {
        raw->incompatible = static_cast<std::uint64_t>(ev.count);
        spdlog::warn("{}: a writer's QoS is incompatible with the reader's ({})", raw->topic->name, ev.policy);
      }
    });
    if (pace_ns <= 0) {
      e->reader->on_sample([shared, &t](const dds::SampleRef& s, const dds::SampleInfo& i) { (*shared)(t, s, i); });
    } else {
      // one pacer per receive thread (the readers of a participant share the vendor's receive thread)
      e->reader->on_sample([shared, &t, pace_ns, owner = this](const dds::SampleRef& s, const dds::SampleInfo& i) {
        thread_local const DdsTap* tap = nullptr;
        thread_local live::ReceivePacer pacer(0);
        if (tap != owner) tap = owner, pacer = live::ReceivePacer(pace_ns);
        const std::int64_t start = steady_ns();
        (*shared)(t, s, i);
        const std::int64_t age = i.source_timestamp_ns > 0 ? system_ns() - i.source_timestamp_ns : 0;
        if (const std::int64_t sleep = pacer.after(start, steady_ns(), age); sleep > 0)
          std::this_thread::sleep_for(std::chrono::nanoseconds(sleep));
      });
    }
    entries_.push_back(std::move(e));
  }
}

DdsTap::~DdsTap() {
  entries_.clear();  // readers before their participants
  control_.reset();
  telemetry_.reset();
}

std::vector<TapTopic> DdsTap::topics() const {
  std::vector<TapTopic> out;
  for (const auto& e : entries_) {
    TapTopic t;
    t.topic = e->topic;
    t.matched_writers = e->reader->matched_writers();
    t.sample_lost = e->lost;
    t.incompatible = e->incompatible;
    t.stats = e->reader->reader_stats();
    out.push_back(t);
  }
  return out;
}

}  // namespace dcalnet::web
