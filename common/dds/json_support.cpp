#include "dds/json_support.hpp"

namespace dcalnet::dds::json_support {

void fail(const std::string& path, const std::string& what) { throw JsonError(path + ": " + what); }

std::string describe(const json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

void check_object(const json& j, std::initializer_list<const char*> keys, const std::string& path) {
  if (!j.is_object()) fail(path, "expected an object, got " + describe(j));
  for (const char* k : keys)
    if (!j.contains(k)) fail(path, std::string("missing member '") + k + "'");
  for (const auto& [k, v] : j.items()) {
    bool known = false;
    for (const char* name : keys) known = known || k == name;
    if (!known) fail(path, "unknown member '" + k + "'");
  }
}

const json& get_array(const json& j, const std::string& path, std::size_t bound) {
  if (!j.is_array()) fail(path, "expected an array, got " + describe(j));
  if (bound > 0 && j.size() > bound)
    fail(path, std::to_string(j.size()) + " elements, more than its bound " + std::to_string(bound));
  return j;
}

json number(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) return "NaN";
  return v > 0 ? "Infinity" : "-Infinity";
}

double get_double(const json& j, const std::string& path) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s == "NaN") return std::numeric_limits<double>::quiet_NaN();
    if (s == "Infinity") return std::numeric_limits<double>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
  }
  fail(path, "expected a number (or \"NaN\", \"Infinity\", \"-Infinity\"), got " + describe(j));
}

bool get_bool(const json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, "expected true or false, got " + describe(j));
  return j.get<bool>();
}

std::string get_string(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "expected a string, got " + describe(j));
  return j.get<std::string>();
}

}  // namespace dcalnet::dds::json_support
