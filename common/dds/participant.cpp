// Participant::create: the one place that knows every backend.
#include "dds/participant.hpp"

#include <stdexcept>

#include "dds/backend_factories.hpp"

namespace dcalnet::dds {

std::unique_ptr<Participant> Participant::create(Backend backend, int domain_id,
                                                 const TransportConfig& transport) {
  switch (backend) {
    case Backend::Cyclone:
      return detail::make_cyclone_participant(domain_id, transport);
    case Backend::FastDds:
      return detail::make_fastdds_participant(domain_id, transport);
  }
  throw std::invalid_argument("Participant::create: unknown backend");
}

}  // namespace dcalnet::dds
