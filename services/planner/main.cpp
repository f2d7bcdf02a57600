// dcalnet-planner: see planner_service.hpp.
#include "planner/planner_service.hpp"
#include "svc/node.hpp"

int main(int argc, char** argv) {
  return dcalnet::svc::service_main("planner", argc, argv, [](const auto& o, const auto& e) {
    return dcalnet::svc::PlannerService(o, e).run();
  });
}
