// Prints every topic type's JSON Schema and the JSON of its first 60 probe samples, one JSON
// document: {"TypeName": {"schema": {...}, "samples": [...]}, ...}. check_schemas.py validates
// each sample against its schema with a real JSON Schema validator.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "dds/json.hpp"
#include "dds/types.hpp"
#include "probe_samples.hpp"

namespace dds = dcalnet::dds;

namespace {
template <class T>
nlohmann::json dump() {
  nlohmann::json samples = nlohmann::json::array();
  for (std::uint64_t i = 0; i < 60; ++i) samples.push_back(dds::probe::make_sample<T>(i));
  return {{"schema", nlohmann::json::parse(dds::json_schema<T>())}, {"samples", samples}};
}
}  // namespace

int main() {
  nlohmann::json all = nlohmann::json::object();
#define DCALNET_DUMP_TYPE(T) all[#T] = dump<dds::T>();
  DCALNET_DDS_TOPIC_TYPES(DCALNET_DUMP_TYPE)
#undef DCALNET_DUMP_TYPE
  std::cout << all.dump() << "\n";
  return 0;
}
