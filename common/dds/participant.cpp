// Participant: the one place that knows every driver, and the generic (type-erased) reader.
#include "dds/participant.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>

#include "dds/backend_factories.hpp"

namespace dcalnet::dds {

namespace driver {
Factory factory(Backend b) {
  switch (b) {
    case Backend::Cyclone:
      return &detail::make_cyclone_driver;
    case Backend::FastDds:
      return &detail::make_fastdds_driver;
  }
  throw std::invalid_argument("dds: unknown backend");
}
}  // namespace driver

std::unique_ptr<Participant> Participant::create(Backend backend, int domain_id, const TransportConfig& transport) {
  ParticipantConfig c;
  c.transport = transport;
  return create_with(backend, domain_id, c);
}

std::unique_ptr<Participant> Participant::create_with(Backend backend, int domain_id, const ParticipantConfig& config) {
  return std::make_unique<Participant>(driver::factory(backend)(domain_id, config));
}

Participant::Participant(std::unique_ptr<driver::ParticipantDriver> driver) : driver_(std::move(driver)) {
  if (!driver_) throw std::invalid_argument("dds: Participant without a driver");
}
Participant::~Participant() = default;

Backend Participant::backend() const { return driver_->backend(); }
int Participant::domain_id() const { return driver_->domain_id(); }

std::unique_ptr<AnyReader> Participant::create_any_reader(const TypeInfo& type, const std::string& topic,
                                                          const QosProfile& qos) {
  return std::make_unique<AnyReader>(*driver_, type, topic, qos);
}

std::unique_ptr<AnyReader> Participant::create_any_reader(const TopicInfo& topic, const QosProfile& qos) {
  return create_any_reader(topic.type(), std::string(topic.name), qos);
}

AnyReader::AnyReader(driver::ParticipantDriver& p, const TypeInfo& type, const std::string& topic,
                     const QosProfile& qos)
    : type_(type), topic_(topic), core_(p, type, topic, qos) {}

namespace {
void check_type(const AnySample& s, const TypeInfo& t) {
  if (&s.type() != &t)
    throw std::invalid_argument("AnyReader: a " + std::string(s.type().name) + " sample for a " +
                                std::string(t.name) + " reader");
}
}  // namespace

bool AnyReader::take(AnySample& out, SampleInfo& info) {
  check_type(out, type_);
  return core_.take(out.get(), &info);
}

bool AnyReader::wait_take(AnySample& out, SampleInfo& info, std::chrono::nanoseconds timeout) {
  check_type(out, type_);
  return core_.wait_take(out.get(), &info, timeout);
}

void AnyReader::on_sample(Handler handler) {
  if (!handler) {
    core_.on_data(nullptr, false);
    return;
  }
  core_.on_data([this, h = std::move(handler)](const void* s, const SampleInfo& i) { h(SampleRef{&type_, s}, i); },
                /*with_info=*/true);
}

void AnyReader::on_json(std::function<void(const nlohmann::json&, const SampleInfo&)> handler) {
  on_sample([h = std::move(handler)](const SampleRef& s, const SampleInfo& i) { h(s.to_json(), i); });
}

}  // namespace dcalnet::dds
