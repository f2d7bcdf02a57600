// dcalnet-monitor: see monitor_service.hpp.
#include "monitor/monitor_service.hpp"
#include "svc/lifecycle.hpp"

int main(int argc, char** argv) {
  using namespace dcalnet::svc;
  return service_main("monitor", argc, argv, [](const ServiceOptions& o, const dcalnet::experiment::Experiment& e) {
    ServiceNode node("monitor", e, backend_of(e, o));
    MonitorService svc(node, o.out);
    return run_lifecycle(node, svc, lifecycle_options(e, "monitor"));
  });
}
