// Compiled only while dcalnet_dds_fastdds does not exist (see CMakeLists.txt).
#include <stdexcept>

#include "dds/backend_factories.hpp"

namespace dcalnet::dds::detail {

std::unique_ptr<Participant> make_fastdds_participant(int /*domain_id*/, const TransportConfig&) {
  throw std::runtime_error("Fast DDS backend not built (common/dds/backends/fastdds/ is missing)");
}

}  // namespace dcalnet::dds::detail
