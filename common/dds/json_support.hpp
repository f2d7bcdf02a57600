#pragma once
// Helpers of the generated JSON code (json.cpp): strict reading with the member's path in every
// error, non-finite doubles as strings. Internal to the messages library.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "dds/json.hpp"
#include "dds/messages.hpp"

namespace dcalnet::dds::json_support {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what);
std::string describe(const json& j);  ///< a short rendering of a value for error messages

/// An object holding exactly `keys` (no unknown, none missing).
void check_object(const json& j, std::initializer_list<const char*> keys, const std::string& path);
/// An array (of at most `bound` elements if bound > 0).
const json& get_array(const json& j, const std::string& path, std::size_t bound);

json number(double v);  ///< finite: a number; else "NaN" | "Infinity" | "-Infinity"
template <class V>
json numbers(const V& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(v.size()); ++i) a.push_back(number(v[i]));
  return a;
}
template <class T>
json numbers(const std::vector<T>& v) {
  json a = json::array();
  for (const T& x : v) a.push_back(number(static_cast<double>(x)));
  return a;
}

double get_double(const json& j, const std::string& path);
bool get_bool(const json& j, const std::string& path);
std::string get_string(const json& j, const std::string& path);

template <class I>
I get_int(const json& j, const std::string& path) {
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (v <= static_cast<std::uint64_t>(std::numeric_limits<I>::max())) return static_cast<I>(v);
  } else if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    if constexpr (std::is_signed_v<I>) {
      if (v >= std::numeric_limits<I>::min() && v <= std::numeric_limits<I>::max()) return static_cast<I>(v);
    } else {
      if (v >= 0 && static_cast<std::uint64_t>(v) <= std::numeric_limits<I>::max()) return static_cast<I>(v);
    }
  } else {
    fail(path, "expected an integer, got " + describe(j));
  }
  fail(path, describe(j) + " is out of range [" + std::to_string(std::numeric_limits<I>::min()) + ", " +
                 std::to_string(std::numeric_limits<I>::max()) + "]");
}

template <class V>
void get_eigen(const json& j, V& out, const std::string& path) {
  const json& a = get_array(j, path, static_cast<std::size_t>(V::MaxRowsAtCompileTime));
  out.resize(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i)
    out[static_cast<Eigen::Index>(i)] = get_double(a[i], path + "[" + std::to_string(i) + "]");
}

template <class E>
json enum_to_json(E v, std::string_view where) {
  const std::string_view n = enum_name(v);
  if (n.empty())
    throw JsonError(std::string(where) + ": " + std::to_string(static_cast<unsigned>(v)) +
                    " is not a value of the enum");
  return std::string(n);
}

template <class E>
E get_enum(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "expected an enum value name, got " + describe(j));
  if (const auto v = enum_from_name<E>(j.get_ref<const std::string&>())) return *v;
  std::string names;
  for (const auto n : EnumNames<E>::names) names += (names.empty() ? "" : ", ") + std::string(n);
  fail(path, describe(j) + " is not one of " + names);
}

}  // namespace dcalnet::dds::json_support
