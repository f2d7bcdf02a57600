// dcalnet-telemetry: see telemetry_service.hpp.
#include <CLI/CLI.hpp>

#include "svc/lifecycle.hpp"
#include "telemetry/telemetry_service.hpp"

int main(int argc, char** argv) {
  using namespace dcalnet::svc;
  std::string record;
  return service_main(
      "telemetry", argc, argv,
      [&](const ServiceOptions& o, const dcalnet::experiment::Experiment& e) {
        ServiceNode node("telemetry", e, backend_of(e, o));
        TelemetryService svc(node, record);
        return run_lifecycle(node, svc, lifecycle_options(e, "telemetry"));
      },
      [&](CLI::App& app) {
        app.add_option("--record", record, "write every telemetry sample to FILE (JSON lines)");
      });
}
