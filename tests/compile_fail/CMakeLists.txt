# Negative-compile tests: size mismatches and out-of-range compile-time indices must not
# compile, each with its own static_assert message (the regex on each snippet's first line);
# the control snippet uses the same operations correctly and must compile. Host compiler only,
# syntax-only: each test takes well under a second.
set(GTO_COMPILE_FAIL_SNIPPETS
  control_compiles        # must compile
  sum_shape_mismatch      # 2x3 + 3x2
  product_inner_mismatch  # 2x3 * 2x3
  me_out_of_range         # me<3, 0>() on a 3x3
  ve_on_matrix            # ve<0>() on a 3x3
  cross_of_4_vectors      # cross of 4-vectors
  lu_non_square           # LU of a 2x3
  block_out_of_range      # block<2, 2, 2, 2>() of a 3x3
)
foreach(snippet IN LISTS GTO_COMPILE_FAIL_SNIPPETS)
  add_test(NAME compile_fail.${snippet}
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSTD=${CMAKE_CXX17_STANDARD_COMPILE_OPTION}
            -DINCLUDE=${PROJECT_SOURCE_DIR}/include -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/${snippet}.cpp
            -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_expect.cmake)
  set_tests_properties(compile_fail.${snippet} PROPERTIES LABELS compile_fail TIMEOUT 60)
endforeach()
