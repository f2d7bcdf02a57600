# Pure libraries (no DDS in any of them but dds/, which is the adapter). Each folder is one target,
# aliased dcalnet::<folder>. Headers are included as "<folder>/<file>.hpp" from common/.
set(DCALNET_COMMON_LIBS core config model trajectory control plant analysis scenario sim linkemu experiment loop mcap live
  study)
foreach(lib IN LISTS DCALNET_COMMON_LIBS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
if(DCALNET_BUILD_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
