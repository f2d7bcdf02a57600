#include "web/dds_tap.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <mutex>
#include <stdexcept>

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
  auto shared = std::make_shared<Handler>(std::move(on_sample));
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
    e->reader->on_sample([shared, &t](const dds::SampleRef& s, const dds::SampleInfo& i) { (*shared)(t, s, i); });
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
