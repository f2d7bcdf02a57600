# dcalnet::study — sweeps of impaired experiments run in process (loop::run_lockstep), cached by
# content hash, margins by bisection. The CLI (`dcalnet study`) adds figures, report and the
# validation runs over DDS.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(dcalnet_study STATIC sweep.cpp study.cpp)
add_library(dcalnet::study ALIAS dcalnet_study)
target_include_directories(dcalnet_study PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dcalnet_study
  PUBLIC dcalnet::config dcalnet::loop dcalnet::experiment dcalnet::scenario dcalnet::linkemu nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp OpenSSL::Crypto dcalnet::warnings)
target_compile_definitions(dcalnet_study PRIVATE DCALNET_VERSION="${PROJECT_VERSION}")
