#pragma once
// Participant-level settings that reach every driver: the transport, DDS Security's builtin
// plugins, and vendor-neutral participant properties. The extension point for anything a
// participant (not an entity) carries: add a field here, read it in each driver's
// create-participant code (backends/<vendor>/*_driver.cpp, function make_participant).
#include <string>
#include <utility>
#include <vector>

#include "dds/transport.hpp"

namespace dcalnet::dds {

/// DDS Security (OMG DDS-Security 1.1 builtin plugins: PKI-DH authentication, access control,
/// AES-GCM-GMAC crypto). Empty = security off. Values are file paths (drivers make them URIs:
/// "file:" + path) of PEM certificates/keys and S/MIME-signed XML documents.
struct SecurityConfig {
  std::string identity_ca;           ///< dds.sec.auth.identity_ca
  std::string identity_certificate;  ///< dds.sec.auth.identity_certificate
  std::string private_key;           ///< dds.sec.auth.private_key
  std::string permissions_ca;        ///< dds.sec.access.permissions_ca
  std::string governance;            ///< dds.sec.access.governance
  std::string permissions;           ///< dds.sec.access.permissions
  bool enabled() const {
    return !identity_ca.empty() || !identity_certificate.empty() || !private_key.empty() ||
           !permissions_ca.empty() || !governance.empty() || !permissions.empty();
  }
  /// The first file that is not set although security is on ("" = all set); drivers refuse a
  /// half-configured participant with its name rather than let the vendor fail obscurely.
  const char* missing() const {
    if (identity_ca.empty()) return "identity_ca";
    if (identity_certificate.empty()) return "identity_certificate";
    if (private_key.empty()) return "private_key";
    if (permissions_ca.empty()) return "permissions_ca";
    if (governance.empty()) return "governance";
    if (permissions.empty()) return "permissions";
    return "";
  }
};

struct ParticipantConfig {
  TransportConfig transport;
  SecurityConfig security;
  /// Extra participant properties (name, value), passed to the vendor as is (Fast DDS: the
  /// participant's PropertyPolicy; Cyclone: refused unless its driver maps the name).
  std::vector<std::pair<std::string, std::string>> properties;
};

}  // namespace dcalnet::dds
