// Look-ups over the generated type table (dds/types.hpp).
#include "dds/type_info.hpp"

#include <nlohmann/json.hpp>

#include "dds/types.hpp"

namespace dcalnet::dds {

const TypeInfo* find_type(std::string_view name) {
  for (const TypeInfo& t : all_types())
    if (t.name == name || t.idl_name == name) return &t;
  return nullptr;
}

nlohmann::json SampleRef::to_json() const {
  nlohmann::json j;
  type->to_json(data, j);
  return j;
}

nlohmann::json AnySample::to_json() const {
  nlohmann::json j;
  type_->to_json(p_.get(), j);
  return j;
}

}  // namespace dcalnet::dds
