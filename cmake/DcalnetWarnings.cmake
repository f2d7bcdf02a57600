# dcalnet_set_warnings(<target>): the project's warning flags, errors in CI (DCALNET_WERROR).
add_library(dcalnet_warnings INTERFACE)
add_library(dcalnet::warnings ALIAS dcalnet_warnings)
target_compile_options(dcalnet_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  $<$<BOOL:${DCALNET_WERROR}>:-Werror>)

if(DCALNET_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

function(dcalnet_set_warnings target)
  target_link_libraries(${target} PRIVATE dcalnet::warnings)
endfunction()
