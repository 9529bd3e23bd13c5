# Negative-compile check, run by ctest (cmake -P): compiles one snippet with the host C++
# compiler (syntax and template instantiation only, no object) and compares the outcome with
# the snippet's own first-line expectation:
#   // expect-error: <regex>   must fail, with a static_assert whose message matches <regex>
#                              (on the line of the 'static assertion failed' diagnostic)
#                              (an unrelated error, e.g. a typo or a missing header, fails the test)
#   // expect-compile          must compile cleanly, warnings as errors (the control: a broken
#                              include path or flag cannot make every snippet "fail correctly")
#
#   -DCXX=<compiler> -DSTD=<e.g. -std=c++17> -DINCLUDE=<include dir> -DSOURCE=<snippet>
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/../../cmake/script_helpers.cmake")  # fail, require_variables

require_variables(CXX STD INCLUDE SOURCE)
file(STRINGS "${SOURCE}" first LIMIT_COUNT 1)
if(first MATCHES "^// expect-error: (.+)$")
  set(expect error)
  string(STRIP "${CMAKE_MATCH_1}" regex)
  string(REPLACE ".*" "[^\n]*" regex "${regex}")  # the message is one line: '.' must not cross lines
elseif(first MATCHES "^// expect-compile")
  set(expect compile)
else()
  fail("${SOURCE}: first line must be '// expect-error: <regex>' or '// expect-compile'")
endif()

execute_process(
  COMMAND "${CXX}" ${STD} -fsyntax-only -Wall -Wextra -Wpedantic -Werror -I "${INCLUDE}" "${SOURCE}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(log "${out}${err}")

if(expect STREQUAL "compile")
  if(NOT rc EQUAL 0)
    fail("control snippet ${SOURCE} does not compile "
                        "(so the negative checks prove nothing):\n${log}")
  endif()
  message("compile_expect: PASS: ${SOURCE} compiles")
  return()
endif()

if(rc EQUAL 0)
  fail("${SOURCE} compiled, but must not (expected a static_assert matching '${regex}')")
endif()
# GCC: "error: static assertion failed: MSG"; Clang: "static assertion failed due to requirement '...': MSG".
if(NOT log MATCHES "static assertion failed[^\n]*(${regex})")
  fail("${SOURCE} failed to compile, but not with a static_assert "
                      "matching '${regex}'. The errors were:\n${log}")
endif()
string(REGEX MATCH "static assertion failed[^\n]*(${regex})[^\n]*" hit "${log}")
message("compile_expect: PASS: ${SOURCE} rejected: ${hit}")
