# Negative-compile check, run by ctest (cmake -P): compiles one snippet with the host C++
# compiler (syntax and template instantiation only, no object) and compares the outcome with
# the snippet's own first-line expectation:
#   // expect-error: <regex>   must fail, with a static_assert whose message matches <regex>
#                              (an unrelated error, e.g. a typo or a missing header, fails the test)
#   // expect-compile          must compile cleanly, warnings as errors (the control: a broken
#                              include path or flag cannot make every snippet "fail correctly")
#
#   -DCXX=<compiler> -DSTD=<e.g. -std=c++17> -DINCLUDE=<include dir> -DSOURCE=<snippet>
cmake_minimum_required(VERSION 3.25)

foreach(v CXX STD INCLUDE SOURCE)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "compile_expect: missing -D${v}=...")
  endif()
endforeach()
file(STRINGS "${SOURCE}" first LIMIT_COUNT 1)
if(first MATCHES "^// expect-error: (.+)$")
  set(expect error)
  string(STRIP "${CMAKE_MATCH_1}" regex)
elseif(first MATCHES "^// expect-compile")
  set(expect compile)
else()
  message(FATAL_ERROR "compile_expect: ${SOURCE}: first line must be '// expect-error: <regex>' or '// expect-compile'")
endif()

execute_process(
  COMMAND "${CXX}" ${STD} -fsyntax-only -Wall -Wextra -Wpedantic -Werror -I "${INCLUDE}" "${SOURCE}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(log "${out}${err}")

if(expect STREQUAL "compile")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "compile_expect: FAIL: control snippet ${SOURCE} does not compile "
                        "(so the negative checks prove nothing):\n${log}")
  endif()
  message("compile_expect: PASS: ${SOURCE} compiles")
  return()
endif()

if(rc EQUAL 0)
  message(FATAL_ERROR "compile_expect: FAIL: ${SOURCE} compiled, but must not (expected a static_assert matching '${regex}')")
endif()
# GCC: "error: static assertion failed: MSG"; Clang: "static assertion failed due to requirement '...': MSG".
if(NOT log MATCHES "static assertion failed[^\n]*${regex}")
  message(FATAL_ERROR "compile_expect: FAIL: ${SOURCE} failed to compile, but not with a static_assert "
                      "matching '${regex}'; the errors were:\n${log}")
endif()
string(REGEX MATCH "static assertion failed[^\n]*${regex}[^\n]*" hit "${log}")
message("compile_expect: PASS: ${SOURCE} rejected: ${hit}")
