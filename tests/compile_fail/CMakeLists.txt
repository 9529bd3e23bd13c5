# Negative-compile tests: size mismatches and out-of-range compile-time indices must not
# compile, each with its own static_assert message (the regex on each snippet's first line);
# the control snippet uses the same operations correctly and must compile. Host compiler only,
# syntax-only: each test takes well under a second.
set(GTO_COMPILE_FAIL_SNIPPETS
  control_compiles
  me_out_of_range
  ve_on_matrix
)
foreach(snippet IN LISTS GTO_COMPILE_FAIL_SNIPPETS)
  add_test(NAME compile_fail.${snippet}
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSTD=${CMAKE_CXX17_STANDARD_COMPILE_OPTION}
            -DINCLUDE=${PROJECT_SOURCE_DIR}/include -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/${snippet}.cpp
            -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_expect.cmake)
  set_tests_properties(compile_fail.${snippet} PROPERTIES LABELS compile_fail TIMEOUT 60)
endforeach()
