// dcalnet-monitor: see monitor_service.hpp.
#include "monitor/monitor_service.hpp"
#include "svc/node.hpp"

int main(int argc, char** argv) {
  return dcalnet::svc::service_main("monitor", argc, argv, [](const auto& o, const auto& e) {
    return dcalnet::svc::MonitorService(o, e).run();
  });
}
