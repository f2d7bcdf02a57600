// dcalnet-telemetry: see telemetry_service.hpp.
#include <CLI/CLI.hpp>

#include "svc/node.hpp"
#include "telemetry/telemetry_service.hpp"

int main(int argc, char** argv) {
  std::string record;
  return dcalnet::svc::service_main(
      "telemetry", argc, argv,
      [&](const auto& o, const auto& e) { return dcalnet::svc::TelemetryService(o, e, record).run(); },
      [&](CLI::App& app) {
        app.add_option("--record", record, "write every telemetry sample to FILE (JSON lines)");
      });
}
