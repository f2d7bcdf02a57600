#pragma once
// The run-time description of a topic type, one per IDL topic struct (generated: dds/types.hpp).
// What tools need to handle a type they know only by name — record, watch, topic echo, the
// generic reader — and what the DDS drivers key their vendor type tables on (index).
//
//   const TypeInfo* t = find_type("JointStateMsg");      // or "dcalnet::msg::JointState"
//   AnySample s(*t);                                     // a default-constructed JointStateMsg
//   nlohmann::json j = s.to_json();
#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace dcalnet::dds {

struct TypeInfo {
  std::string_view name;      ///< C++ name, e.g. "JointStateMsg"
  std::string_view idl_name;  ///< the DDS type name, e.g. "dcalnet::msg::JointState"
  std::size_t index = 0;      ///< position in all_types()
  std::string_view schema;    ///< JSON Schema (draft 2020-12) of to_json's output, as text
  void* (*create)() = nullptr;                    ///< new default-constructed sample
  void (*destroy)(void*) noexcept = nullptr;
  void (*copy)(const void* from, void* to) = nullptr;
  void (*to_json)(const void* sample, nlohmann::json& out) = nullptr;
  void (*from_json)(const nlohmann::json& in, void* sample) = nullptr;  ///< throws JsonError
  std::string (*key)(const void* sample) = nullptr;  ///< the instance key as text ("1", "controller")
};

/// The TypeInfo of topic type T (specialised for every topic type in dds/types.hpp).
template <class T>
const TypeInfo& type_info();

/// Every topic type, in IDL order (TypeInfo::index is the position).
std::span<const TypeInfo> all_types();

/// The type with this C++ or IDL name, or nullptr.
const TypeInfo* find_type(std::string_view name);

/// A sample of a type known at run time, not owned (valid as long as what it points to).
struct SampleRef {
  const TypeInfo* type = nullptr;
  const void* data = nullptr;
  nlohmann::json to_json() const;
};

/// An owned sample of a type known at run time.
class AnySample {
 public:
  explicit AnySample(const TypeInfo& t) : type_(&t), p_(t.create(), t.destroy) {}
  const TypeInfo& type() const { return *type_; }
  void* get() { return p_.get(); }
  const void* get() const { return p_.get(); }
  nlohmann::json to_json() const;
  SampleRef ref() const { return {type_, p_.get()}; }

 private:
  const TypeInfo* type_;
  std::unique_ptr<void, void (*)(void*) noexcept> p_;
};

}  // namespace dcalnet::dds
