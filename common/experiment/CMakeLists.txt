add_library(dcalnet_experiment STATIC experiment.cpp)
add_library(dcalnet::experiment ALIAS dcalnet_experiment)
target_link_libraries(dcalnet_experiment
  PUBLIC dcalnet::core dcalnet::config dcalnet::control dcalnet::scenario dcalnet::linkemu
  PRIVATE yaml-cpp spdlog::spdlog dcalnet::warnings)
# Default QoS / transport profiles come from the source tree's deploy/ (DCALNET_DEPLOY_DIR overrides).
target_compile_definitions(dcalnet_experiment PRIVATE
  DCALNET_DEFAULT_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy"
  # The PKI of secured experiments (security.dir unset): made on first use, git-ignored.
  DCALNET_DEFAULT_PKI_DIR="${CMAKE_BINARY_DIR}/security")
