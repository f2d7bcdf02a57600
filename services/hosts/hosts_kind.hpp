#pragma once
// The hosts file (hosts_file.hpp) as a kind of configuration: what `dcalnet check FILE` recognises
// and validates — through load_hosts, the loader `dcalnet hosts check` and `launch --hosts` use —
// and what docs/CONFIG.md documents.
#include "config/config.hpp"

namespace dcalnet::hosts {

config::Kind kind();  ///< "hosts"

}  // namespace dcalnet::hosts
