// dcalnet-controller: see controller_service.hpp.
#include <CLI/CLI.hpp>

#include "controller/controller_service.hpp"
#include "svc/node.hpp"

int main(int argc, char** argv) {
  dcalnet::svc::ControllerFaults faults;
  return dcalnet::svc::service_main(
      "controller", argc, argv,
      [&](const auto& o, const auto& e) { return dcalnet::svc::ControllerService(o, e, faults).run(); },
      [&](CLI::App& app) {
        app.add_option("--fail-after-states", faults.fail_after_states,
                       "fault injection: exit abnormally (code 3) after answering N states");
        app.add_option("--resume-warmup", faults.resume_warmup_s,
                       "after a restart: seconds of states watched before the first torque")
            ->check(CLI::Range(0.0, 10.0));
      });
}
