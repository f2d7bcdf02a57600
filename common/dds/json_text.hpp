#pragma once
// The pieces of the generated JSON text writers (dds::append_json in dds/json.hpp): JSON text
// written straight into a string, without an nlohmann tree — the recorder's and the watcher's hot
// path (five topics at 1 kHz).
//
// The text is the same JSON value as dds::to_json(msg).dump(): keys in the same (sorted) order,
// integers as integers, doubles in their shortest round-trip form (std::to_chars) with ".0" added
// to integral values so that they stay doubles (-0.0 keeps its sign), non-finite doubles as the
// strings "NaN", "Infinity", "-Infinity", strings escaped as JSON requires.
#include <charconv>
#include <string>
#include <string_view>
#include <type_traits>

namespace dcalnet::dds::json_text {

void append_number(std::string& out, double v);        ///< one double (see above)
void append_string(std::string& out, std::string_view s);  ///< one JSON string literal

template <class Int>
void append_int(std::string& out, Int v) {
  if constexpr (std::is_same_v<Int, bool>) {
    out += v ? "true" : "false";
  } else {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
  }
}

/// `"name":`, with the comma before every key but the first.
inline void key(std::string& out, std::string_view name, bool first) {
  if (!first) out += ',';
  out += '"';
  out += name;
  out += "\":";
}

}  // namespace dcalnet::dds::json_text
