# One folder per program / test group; each folder's CMakeLists.txt defines its own targets.
# dcalnet_system_test(NAME SOURCES src... LIBS lib... LABEL label TIMEOUT s [SERIAL] [DEFINES d...]
#                     [DEPENDS target...])
# A GoogleTest program that launches the built services through tests/system/system_util.*: it
# knows the bin, source and test-runs folders, is rebuilt with the programs it starts (dcalnet and
# the services, plus DEPENDS), and its tests are discovered with the label and timeout given.
function(dcalnet_system_test name)
  cmake_parse_arguments(PARSE_ARGV 1 A "SERIAL" "LABEL;TIMEOUT" "SOURCES;LIBS;DEFINES;DEPENDS")
  add_executable(${name} ${A_SOURCES} ${PROJECT_SOURCE_DIR}/tests/system/system_util.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/system)
  target_link_libraries(${name} PRIVATE ${A_LIBS} nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    DCALNET_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    DCALNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DCALNET_TEST_RUNS_DIR="${CMAKE_BINARY_DIR}/test-runs"
    ${A_DEFINES})
  dcalnet_set_warnings(${name})
  foreach(t dcalnet dcalnet_planner_exe dcalnet_controller_exe dcalnet_plant_exe dcalnet_monitor_exe
            dcalnet_telemetry_exe ${A_DEPENDS})
    if(TARGET ${t})
      add_dependencies(${name} ${t})
    endif()
  endforeach()
  set(props LABELS ${A_LABEL} TIMEOUT ${A_TIMEOUT})
  if(A_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  include(GoogleTest)
  gtest_discover_tests(${name} PROPERTIES ${props} DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB _dcalnet_subdirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _dcalnet_subdirs)
foreach(d IN LISTS _dcalnet_subdirs)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${d} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
