// Compiled only while dcalnet_dds_fastdds does not exist (see CMakeLists.txt).
#include <stdexcept>

#include "dds/backend_factories.hpp"

namespace dcalnet::dds::detail {

std::unique_ptr<driver::ParticipantDriver> make_fastdds_driver(int /*domain_id*/, const ParticipantConfig&) {
  throw std::runtime_error("Fast DDS driver not built (common/dds/backends/fastdds/ is missing)");
}

}  // namespace dcalnet::dds::detail
