// The type-erased view of the topic table (topics.hpp).
#include "dds/topics.hpp"

#include <array>

#include "dds/types.hpp"

namespace dcalnet::dds {

std::string_view to_string(DomainRole d) { return d == DomainRole::Control ? "control" : "telemetry"; }

std::span<const TopicInfo> all_topics() {
#define DCALNET_DDS_TOPIC_INFO(id, T, name, qos, domain, what) \
  TopicInfo{name, qos, DomainRole::domain, what, &type_info<T>},
  static const TopicInfo kTopics[] = {DCALNET_DDS_TOPICS(DCALNET_DDS_TOPIC_INFO)};
#undef DCALNET_DDS_TOPIC_INFO
  return kTopics;
}

const TopicInfo* find_topic(std::string_view name) {
  for (const TopicInfo& t : all_topics())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace dcalnet::dds
