# Multi-process tests of `dcalnet launch` (label `system`, run under netguard in CI, serially:
# each starts five processes on a 2-core machine, and their timing tests must not compete).
if(NOT DCALNET_BUILD_DDS)
  return()
endif()
# TIMEOUT per test: the longest (a lockstep case ii run) is bounded by the launcher's --timeout 240.
dcalnet_system_test(test_system SOURCES test_system.cpp LABEL system TIMEOUT 300 SERIAL
  LIBS dcalnet::launcher dcalnet::launcher_proc dcalnet::sim dcalnet::scenario)
