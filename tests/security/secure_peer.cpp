// secure_peer — one DDS participant of the security tests, in a process of its own (a secured
// and an unsecured participant never share a process: each vendor keeps one security setting per
// domain instance).
//
//   secure_peer ROLE VENDOR IDENTITY DOMAIN PKI_DIR [N] [SECONDS] [TRANSPORT_YAML]
//     ROLE      pub-state   publish N joint_state samples (q = kPlainValue, a known plaintext)
//               sub-state   read joint_state for up to SECONDS; success once N arrived
//               pub-command publish torque_command samples for SECONDS (the intruder)
//               sub-command read torque_command for SECONDS (the plant's side)
//     IDENTITY  <who>.<vendor> stem of the PKI's certificate files (e.g. plant.cyclone), or
//               "none" for an unauthenticated participant
//     TRANSPORT_YAML a transport profile (deploy/dds/*.yaml form); default loopback only
//
// Prints one line per event ("matched N", "sent N", "got N", "refused: <why>") and exits 0 when
// the role's goal was met, 1 when not, 3 when the participant could not be created, 4 when the
// writer or reader could not be created (access control), 2 on bad arguments.
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "dds/participant.hpp"
#include "dds/qos.hpp"
#include "dds/transport.hpp"

using namespace dcalnet;
using Clock = std::chrono::steady_clock;

namespace {
/// Written into every joint_state q: the test looks for its 8 bytes on the wire.
constexpr double kPlainValue = 1234.5678125;
}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: secure_peer ROLE VENDOR IDENTITY DOMAIN PKI_DIR [N] [SECONDS] [TRANSPORT_YAML]\n");
    return 2;
  }
  const std::string role = argv[1], vendor = argv[2], identity = argv[3], pki = argv[5];
  const int domain = std::stoi(argv[4]);
  const int n = argc > 6 ? std::stoi(argv[6]) : 200;
  const double seconds = argc > 7 ? std::stod(argv[7]) : 20.0;
  const std::string transport_file = argc > 8 ? argv[8] : "";
  const auto backend = dds::backend_from_string(vendor);
  if (!backend) return 2;
  dds::ParticipantConfig pc;
  try {
    if (!transport_file.empty()) pc.transport = dds::load_transport(transport_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "secure_peer: %s\n", e.what());
    return 2;
  }
  if (identity != "none") {
    pc.security.identity_ca = pc.security.permissions_ca = pki + "/ca.pem";
    pc.security.identity_certificate = pki + "/" + identity + ".pem";
    pc.security.private_key = pki + "/" + identity + ".key.pem";
    pc.security.governance = pki + "/governance.p7s";
    pc.security.permissions = pki + "/permissions.p7s";
  }
  dds::QosProfile q;
  q.name = "secure_peer";
  q.reliability = dds::QosProfile::Reliability::Reliable;
  q.history_depth = n + 10;
  // The command roles use the experiments' own profile (its 5 ms deadline makes any other writer
  // incompatible with the plant's reader): the forger looks like the controller on the wire.
  dds::QosProfile cmd_qos = q;
  try {
    if (role == "pub-command" || role == "sub-command") cmd_qos = dds::load_qos_profile(DCALNET_QOS_FILE, "control_command");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "secure_peer: %s\n", e.what());
    return 2;
  }
  std::unique_ptr<dds::Participant> p;
  try {
    p = dds::Participant::create_with(*backend, domain, pc);
  } catch (const std::exception& e) {
    std::printf("refused: participant: %s\n", e.what());
    return 3;
  }
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  try {
    if (role == "pub-state") {
      std::unique_ptr<dds::Writer<dds::JointStateMsg>> w;
      try {
        w = p->create_writer<dds::JointStateMsg>("dcalnet/joint_state", q);
      } catch (const std::exception& e) {
        std::printf("refused: writer: %s\n", e.what());
        return 4;
      }
      while (w->matched_readers() < 1 && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::printf("matched %d\n", w->matched_readers());
      std::fflush(stdout);
      if (w->matched_readers() < 1) return 1;
      for (int i = 0; i < n; ++i) {
        dds::JointStateMsg m;
        m.seq = static_cast<std::uint64_t>(i);
        m.q.setConstant(2, kPlainValue);
        m.qd.setZero(2);
        w->write(m);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      w->wait_for_acknowledgments(std::chrono::seconds(5));
      std::printf("sent %d\n", n);
      return 0;
    }
    if (role == "pub-command") {
      std::unique_ptr<dds::Writer<dds::TorqueCommandMsg>> w;
      try {
        w = p->create_writer<dds::TorqueCommandMsg>("dcalnet/torque_command", cmd_qos);
      } catch (const std::exception& e) {
        std::printf("refused: writer: %s\n", e.what());
        return 4;
      }
      std::printf("writer created\n");
      std::fflush(stdout);
      int sent = 0, matched = 0;
      while (Clock::now() < deadline) {
        // What a forger on the control domain would send: the experiment's robot id (1), a
        // plausible command stream, a torque that would throw the arm.
        dds::TorqueCommandMsg m;
        m.robot_id = 1;
        m.seq = static_cast<std::uint64_t>(sent);
        m.state_seq = static_cast<std::uint64_t>(sent);
        m.tau.setConstant(2, 99.0);
        m.law = "dcal";
        w->write(m);
        ++sent;
        matched = std::max(matched, w->matched_readers());
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      std::printf("sent %d matched %d\n", sent, matched);
      return 0;
    }
    if (role == "sub-state" || role == "sub-command") {
      int got = 0, matched = 0;
      const auto loop = [&](auto& r, auto& m) {
        while (Clock::now() < deadline && (role == "sub-command" || got < n)) {
          while (r->take(m)) ++got;
          matched = std::max(matched, r->matched_writers());
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
      };
      try {
        if (role == "sub-state") {
          auto r = p->create_reader<dds::JointStateMsg>("dcalnet/joint_state", q);
          dds::JointStateMsg m;
          loop(r, m);
        } else {
          auto r = p->create_reader<dds::TorqueCommandMsg>("dcalnet/torque_command", cmd_qos);
          dds::TorqueCommandMsg m;
          loop(r, m);
        }
      } catch (const std::exception& e) {
        std::printf("refused: reader: %s\n", e.what());
        return 4;
      }
      std::printf("got %d matched %d\n", got, matched);
      return got >= n ? 0 : 1;
    }
  } catch (const std::exception& e) {
    std::printf("error: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "secure_peer: unknown role '%s'\n", role.c_str());
  return 2;
}
