#pragma once
// Internal seam between Participant::create and the vendor backends. Each backend library defines
// one factory; participant.cpp dispatches on dds::Backend. Not for services: they call
// Participant::create.
//
// make_fastdds_participant is defined by dcalnet_dds_fastdds (common/dds/backends/fastdds/) when
// that target exists, otherwise by a stub in dcalnet_dds that throws "Fast DDS backend not built".
#include <memory>

#include "dds/participant.hpp"
#include "dds/transport.hpp"

namespace dcalnet::dds::detail {

std::unique_ptr<Participant> make_cyclone_participant(int domain_id, const TransportConfig&);
std::unique_ptr<Participant> make_fastdds_participant(int domain_id, const TransportConfig&);

}  // namespace dcalnet::dds::detail
