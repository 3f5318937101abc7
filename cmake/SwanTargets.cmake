# Compile options shared by SWAN's own targets (never applied to third-party code).
function(swan_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                           -Wimplicit-fallthrough)
  if(SWAN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
