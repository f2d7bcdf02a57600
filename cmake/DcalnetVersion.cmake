# Script mode (cmake -P), run at every build by services/dcalnet: writes the header `--version`
# prints from `git describe` of the checkout as it is now, not as it was at configure time.
# configure_file rewrites OUT only when the text changed, so an unchanged checkout rebuilds nothing.
#   -DSRC=version.hpp.in -DOUT=.../dcalnet_version.hpp -DTOP=<source dir> -DPROJECT_VERSION=x.y.z -DGIT=<git or "">
set(DCALNET_GIT_DESCRIBE "unknown")
if(GIT)
  execute_process(COMMAND ${GIT} describe --always --dirty --tags WORKING_DIRECTORY ${TOP}
                  OUTPUT_VARIABLE _describe RESULT_VARIABLE _rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(_rc EQUAL 0 AND NOT _describe STREQUAL "")
    set(DCALNET_GIT_DESCRIBE "${_describe}")
  endif()
endif()
configure_file(${SRC} ${OUT} @ONLY)
