# Helpers for the check scripts that ctest runs in script mode (cmake -P), such as
# tests/compile_fail/compile_expect.cmake and tests/resources/check_resources.cmake.
# Messages are prefixed with the running script's name (compile_expect: ..., check_resources: ...).
include_guard(GLOBAL)

get_filename_component(GTO_SCRIPT_NAME "${CMAKE_SCRIPT_MODE_FILE}" NAME_WE)
if(GTO_SCRIPT_NAME STREQUAL "")
  set(GTO_SCRIPT_NAME "${CMAKE_CURRENT_LIST_FILE}")
endif()

# fail(<text>...): prints the arguments, concatenated exactly (ARGVn keeps their semicolons),
# as is (NOTICE), then stops with a short fatal error: FATAL_ERROR would re-wrap a compiler log.
function(fail)
  set(msg "")
  math(EXPR last "${ARGC} - 1")
  foreach(i RANGE ${last})
    string(APPEND msg "${ARGV${i}}")
  endforeach()
  message(NOTICE "${GTO_SCRIPT_NAME}: FAIL: ${msg}")
  message(FATAL_ERROR "${GTO_SCRIPT_NAME}: failed (see above)")
endfunction()

# require_variables(<name>...): fail unless every named variable is set and not empty
# (given on the command line as -D<name>=...).
function(require_variables)
  foreach(v IN LISTS ARGN)
    if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
      fail("missing -D${v}=...")
    endif()
  endforeach()
endfunction()
