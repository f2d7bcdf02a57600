#pragma once
// Every kind of configuration file the project reads, declared with dcalnet::config: what
// `dcalnet check` recognises and validates, and what docs/CONFIG.md documents (generated from
// these schemas; tests/config fails when the committed file differs).
//
// A new file format adds one line to kinds() in config_kinds.cpp (its schema lives with its loader).
#include <string>
#include <vector>

#include "config/config.hpp"

namespace dcalnet::cli {

/// In the order docs/CONFIG.md presents them.
const std::vector<config::Kind>& config_kinds();
/// docs/CONFIG.md, exactly.
std::string config_reference();

}  // namespace dcalnet::cli
