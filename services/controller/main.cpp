// dcalnet-controller: see controller_service.hpp.
#include <CLI/CLI.hpp>

#include "controller/controller_service.hpp"
#include "svc/lifecycle.hpp"

int main(int argc, char** argv) {
  using namespace dcalnet::svc;
  ControllerFaults faults;
  std::string path = "callback";
  return service_main(
      "controller", argc, argv,
      [&](const ServiceOptions& o, const dcalnet::experiment::Experiment& e) {
        ServiceNode node("controller", e, backend_of(e, o));
        ControllerService svc(node, faults, path == "callback" ? LoopPath::Callback : LoopPath::Thread);
        return run_lifecycle(node, svc, lifecycle_options(e, "controller"));
      },
      [&](CLI::App& app) {
        app.add_option("--fail-after-states", faults.fail_after_states,
                       "fault injection: exit abnormally (code 1) after answering N states");
        app.add_option("--resume-warmup", faults.resume_warmup_s,
                       "after a restart: seconds of states watched before the first torque")
            ->check(CLI::Range(0.0, 10.0));
        app.add_option("--loop-path", path, "where a state is answered: callback (in the reader's callback) | "
                                            "thread (queued for the service thread)")
            ->check(CLI::IsMember({"callback", "thread"}));
      });
}
