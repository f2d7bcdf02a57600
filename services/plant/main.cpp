// dcalnet-plant: see plant_service.hpp.
#include <CLI/CLI.hpp>

#include "plant/plant_service.hpp"
#include "svc/lifecycle.hpp"

int main(int argc, char** argv) {
  using namespace dcalnet::svc;
  std::string path = "callback";
  return service_main(
      "plant", argc, argv,
      [&](const ServiceOptions& o, const dcalnet::experiment::Experiment& e) {
        ServiceNode node("plant", e, backend_of(e, o));
        PlantService svc(node, path == "callback");
        return run_lifecycle(node, svc, lifecycle_options(e, "plant"));
      },
      [&](CLI::App& app) {
        app.add_option("--loop-path", path, "lockstep: where a step completes: callback (in the command "
                                            "reader's callback) | thread (on the service thread)")
            ->check(CLI::IsMember({"callback", "thread"}));
      });
}
