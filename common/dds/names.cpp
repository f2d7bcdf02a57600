// Backend, event and GUID names, the DCALNET_DDS environment switch.
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "dds/entity.hpp"

namespace dcalnet::dds {

std::string_view to_string(Backend b) {
  switch (b) {
    case Backend::Cyclone:
      return "cyclone";
    case Backend::FastDds:
      return "fastdds";
  }
  return "?";
}

std::optional<Backend> backend_from_string(std::string_view s) {
  if (s == "cyclone") return Backend::Cyclone;
  if (s == "fastdds") return Backend::FastDds;
  return std::nullopt;
}

Backend default_backend() {
  const char* env = std::getenv("DCALNET_DDS");
  if (env == nullptr || *env == '\0') return Backend::Cyclone;  // unset or empty: the default
  if (auto b = backend_from_string(env)) return *b;
  throw std::invalid_argument(std::string("DCALNET_DDS='") + env +
                              "' is not a DDS backend (expected 'cyclone' or 'fastdds')");
}

std::string_view to_string(Event::Kind k) {
  switch (k) {
    case Event::Kind::PublicationMatched:
      return "publication_matched";
    case Event::Kind::SubscriptionMatched:
      return "subscription_matched";
    case Event::Kind::OfferedIncompatibleQos:
      return "offered_incompatible_qos";
    case Event::Kind::RequestedIncompatibleQos:
      return "requested_incompatible_qos";
    case Event::Kind::OfferedDeadlineMissed:
      return "offered_deadline_missed";
    case Event::Kind::RequestedDeadlineMissed:
      return "requested_deadline_missed";
    case Event::Kind::LivelinessLost:
      return "liveliness_lost";
    case Event::Kind::LivelinessChanged:
      return "liveliness_changed";
    case Event::Kind::SampleLost:
      return "sample_lost";
  }
  return "?";
}

std::string to_string(const Guid& g) {
  std::string s;
  s.reserve(33);
  char b[3];
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (i == 12) s += '|';
    std::snprintf(b, sizeof b, "%02x", static_cast<unsigned>(g[i]));
    s += b;
  }
  return s;
}

}  // namespace dcalnet::dds
