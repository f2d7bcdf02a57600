#pragma once
// Strict YAML field readers shared by the QoS and transport loaders (internal to dcalnet_dds_api).
// Every error names the file, the context (profile or section) and the key.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace dcalnet::dds::detail {

template <class Error>
class StrictMap {
 public:
  StrictMap(const YAML::Node& node, std::filesystem::path file, std::string context)
      : node_(node), file_(std::move(file)), context_(std::move(context)) {
    if (!node_.IsMap()) fail("", "must be a mapping");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    std::string msg = file_.string() + ": " + context_;
    if (!key.empty()) msg += ": key '" + key + "'";
    throw Error(msg + ": " + what);
  }

  /// Rejects every key not in `known` (call once all keys are listed).
  void reject_unknown(const std::set<std::string>& known) const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (!known.contains(k)) {
        std::string list;
        for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
        fail(k, "unknown key (known: " + list + ")");
      }
    }
  }

  YAML::Node required(const std::string& key) const {
    const YAML::Node v = node_[key];
    if (!v) fail(key, "missing (every key must be set explicitly)");
    return v;
  }

  std::string scalar(const std::string& key) const {
    const YAML::Node v = required(key);
    if (!v.IsScalar()) fail(key, "must be a scalar");
    return v.Scalar();
  }

  double number(const std::string& key, double lo, double hi) const {
    const std::string s = scalar(key);
    double x = 0.0;
    try {
      std::size_t used = 0;
      x = std::stod(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
    } catch (const std::exception&) {
      fail(key, "'" + s + "' is not a number");
    }
    if (!std::isfinite(x) || x < lo || x > hi)
      fail(key, "'" + s + "' is out of range [" + fmt_num(lo) + ", " + fmt_num(hi) + "]");
    return x;
  }

  long integer(const std::string& key, long lo, long hi) const {
    const std::string s = scalar(key);
    long x = 0;
    try {
      std::size_t used = 0;
      x = std::stol(s, &used, 10);
      if (used != s.size()) throw std::invalid_argument(s);
    } catch (const std::exception&) {
      fail(key, "'" + s + "' is not an integer");
    }
    if (x < lo || x > hi)
      fail(key, "'" + s + "' is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }

  bool boolean(const std::string& key) const {
    const std::string s = scalar(key);
    if (s == "true") return true;
    if (s == "false") return false;
    fail(key, "'" + s + "' is not a boolean (true | false)");
  }

  /// One of `choices` (listed in the error).
  template <class E>
  E choice(const std::string& key, const std::vector<std::pair<std::string, E>>& choices) const {
    const std::string s = scalar(key);
    std::string list;
    for (const auto& [name, value] : choices) {
      if (name == s) return value;
      list += (list.empty() ? "" : " | ") + name;
    }
    fail(key, "'" + s + "' is not one of " + list);
  }

  std::vector<std::string> string_list(const std::string& key) const {
    const YAML::Node v = required(key);
    if (!v.IsSequence()) fail(key, "must be a list");
    std::vector<std::string> out;
    for (const auto& e : v) {
      if (!e.IsScalar() || e.Scalar().empty()) fail(key, "entries must be non-empty strings");
      out.push_back(e.Scalar());
    }
    return out;
  }

 private:
  static std::string fmt_num(double x) {
    std::string s = std::to_string(x);
    while (s.size() > 1 && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }

  YAML::Node node_;
  std::filesystem::path file_;
  std::string context_;
};

/// Parses `file`, turning yaml-cpp errors into Error naming the file.
template <class Error>
YAML::Node load_yaml_file(const std::filesystem::path& file) {
  try {
    return YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw Error(file.string() + ": cannot open file");
  } catch (const YAML::Exception& e) {
    throw Error(file.string() + ": YAML syntax error: " + e.what());
  }
}

}  // namespace dcalnet::dds::detail
