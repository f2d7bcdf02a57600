#include "web/fast_json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace dcalnet::web {

namespace {

template <class Int>
void append_int(std::string& out, Int v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

template <class V>
void append_vec(std::string& out, const V& v) {
  out += '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    append_number(out, v[i]);
  }
  out += ']';
}

/// `"name":` (with the comma before every key but the first)
void key(std::string& out, const char* name, bool first = false) {
  if (!first) out += ',';
  out += '"';
  out += name;
  out += "\":";
}

}  // namespace

void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {  // as dds::to_json: strings the schema allows (they round-trip)
    out += std::isnan(v) ? "\"NaN\"" : v > 0 ? "\"Infinity\"" : "\"-Infinity\"";
    return;
  }
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  const std::string_view s(buf, static_cast<std::size_t>(r.ptr - buf));
  out += s;
  if (s.find_first_of(".e") == std::string_view::npos) out += ".0";
}

void append_string(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char u[8];
          std::snprintf(u, sizeof u, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += u;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

// Keys in nlohmann's (std::map) order: sorted.
void append_json(std::string& out, const dds::JointStateMsg& m) {
  key(out += '{', "plant_time", true), append_number(out, m.plant_time);
  key(out, "q"), append_vec(out, m.q);
  key(out, "qd"), append_vec(out, m.qd);
  key(out, "robot_id"), append_int(out, m.robot_id);
  key(out, "send_stamp_ns"), append_int(out, m.send_stamp_ns);
  key(out, "seq"), append_int(out, m.seq);
  out += '}';
}

void append_json(std::string& out, const dds::TorqueCommandMsg& m) {
  key(out += '{', "law", true), append_string(out, m.law);
  key(out, "robot_id"), append_int(out, m.robot_id);
  key(out, "send_stamp_ns"), append_int(out, m.send_stamp_ns);
  key(out, "seq"), append_int(out, m.seq);
  key(out, "state_seq"), append_int(out, m.state_seq);
  key(out, "tau"), append_vec(out, m.tau);
  out += '}';
}

void append_json(std::string& out, const dds::ParamEstimateMsg& m) {
  key(out += '{', "law", true), append_string(out, m.law);
  key(out, "robot_id"), append_int(out, m.robot_id);
  key(out, "seq"), append_int(out, m.seq);
  key(out, "t"), append_number(out, m.t);
  key(out, "theta_hat"), append_vec(out, m.theta_hat);
  out += '}';
}

void append_json(std::string& out, const dds::PlantTruthMsg& m) {
  key(out += '{', "payload_mass", true), append_number(out, m.payload_mass);
  key(out, "q"), append_vec(out, m.q);
  key(out, "qd"), append_vec(out, m.qd);
  key(out, "robot_id"), append_int(out, m.robot_id);
  key(out, "seq"), append_int(out, m.seq);
  key(out, "t"), append_number(out, m.t);
  key(out, "theta"), append_vec(out, m.theta);
  out += '}';
}

}  // namespace dcalnet::web
