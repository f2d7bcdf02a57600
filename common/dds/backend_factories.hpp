#pragma once
// Internal seam between Participant::create and the vendor drivers. Each driver library defines
// one factory; participant.cpp dispatches on dds::Backend. Not for services: they call
// Participant::create.
//
// make_fastdds_driver is defined by dcalnet_dds_fastdds (common/dds/backends/fastdds/) when that
// target exists, otherwise by a stub in dcalnet_dds that throws "Fast DDS driver not built".
#include <memory>

#include "dds/driver.hpp"

namespace dcalnet::dds::detail {

std::unique_ptr<driver::ParticipantDriver> make_cyclone_driver(int domain_id, const ParticipantConfig&);
std::unique_ptr<driver::ParticipantDriver> make_fastdds_driver(int domain_id, const ParticipantConfig&);

}  // namespace dcalnet::dds::detail
