// dcalnet-planner: see planner_service.hpp.
#include "planner/planner_service.hpp"
#include "svc/lifecycle.hpp"

int main(int argc, char** argv) {
  using namespace dcalnet::svc;
  return service_main("planner", argc, argv, [](const ServiceOptions& o, const dcalnet::experiment::Experiment& e) {
    ServiceNode node("planner", e, backend_of(e, o));
    PlannerService svc(node);
    return run_lifecycle(node, svc, lifecycle_options(e, "planner"));
  });
}
