// dcalnet reproduce: placeholder until the study is written.
#include "subcommand.hpp"
namespace dcalnet::cli {
void register_reproduce(CLI::App& root, Registry& reg) {
  CLI::App* sub = root.add_subcommand("reproduce", "Reproduce section 4");
  reg.push_back({sub, [] { return 0; }});
}
}  // namespace dcalnet::cli
