// dcalnet-plant: see plant_service.hpp.
#include "plant/plant_service.hpp"
#include "svc/node.hpp"

int main(int argc, char** argv) {
  return dcalnet::svc::service_main("plant", argc, argv, [](const auto& o, const auto& e) {
    return dcalnet::svc::PlantService(o, e).run();
  });
}
