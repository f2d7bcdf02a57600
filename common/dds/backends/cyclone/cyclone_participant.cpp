#include <stdexcept>

#include "dds/backend_factories.hpp"

namespace dcalnet::dds::detail {
std::unique_ptr<Participant> make_cyclone_participant(int, const TransportConfig&) {
  throw std::runtime_error("Cyclone backend: work in progress");
}
}  // namespace dcalnet::dds::detail
