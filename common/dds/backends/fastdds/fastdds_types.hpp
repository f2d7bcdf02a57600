#pragma once
// Internal to the Fast DDS driver: the per-type table the generated converters fill
// (fastdds_types_gen.cpp, from idl/dcalnet.idl).
#include <cstddef>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace dcalnet::dds::fastdds {

/// One topic type: fastddsgen's TopicDataType and class, and the converters between the plain
/// struct and that class (type-erased; nullptr on success, else a static reason).
struct FastType {
  eprosima::fastdds::dds::TopicDataType* (*make_pubsub)();  ///< new; TypeSupport takes ownership
  void* (*create)();                                        ///< new fastddsgen sample
  void (*destroy)(void*) noexcept;
  const char* (*to_fast)(const void* plain, void* sample);
  const char* (*from_fast)(const void* sample, void* plain);
};
const FastType& fast_type(std::size_t type_index);

}  // namespace dcalnet::dds::fastdds
