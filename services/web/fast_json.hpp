#pragma once
// JSON text of the 1 kHz message types written straight from the structs, without building an
// nlohmann tree per sample (the recorder's and the watcher's hot path: five topics at 1 kHz).
//
// The text is the same JSON value as dds::to_json(msg).dump(): the same keys in the same (sorted)
// order, integers as integers, doubles in their shortest round-trip form (std::to_chars) with
// ".0" added to integral values so that they stay doubles (-0.0 keeps its sign), non-finite
// doubles as the strings "NaN", "Infinity", "-Infinity" (as dds::to_json, which the schemas
// allow), strings escaped as JSON requires. A test compares the
// two on random and edge-case values.
#include <cstdint>
#include <string>

#include "dds/messages.hpp"

namespace dcalnet::web {

void append_json(std::string& out, const dds::JointStateMsg& m);
void append_json(std::string& out, const dds::TorqueCommandMsg& m);
void append_json(std::string& out, const dds::ParamEstimateMsg& m);
void append_json(std::string& out, const dds::PlantTruthMsg& m);

/// One double as JSON (see above).
void append_number(std::string& out, double v);
/// One string as a JSON string literal.
void append_string(std::string& out, std::string_view s);

}  // namespace dcalnet::web
