# bench_matreduce without a GPU: bad input is refused with exit status 2 and a clear message,
# and --cpu-only checks the CPU serial product against the float64 reference.
if(NOT TARGET bench_matreduce)
  return()  # built only with CUDA and GTO_BUILD_DEMOS
endif()

# bench_matreduce_bad_<name>: ARGS must exit with status 2 and print a message matching REGEX.
function(gto_bench_bad_input name regex)
  add_test(NAME bench_matreduce_bad_${name}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:bench_matreduce> "-DARGS=${ARGN}" -DEXPECT_RC=2
            "-DEXPECT_REGEX=${regex}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
endfunction()
gto_bench_bad_input(size0 "bad size '0': need at least one matrix" --sizes 0)
gto_bench_bad_input(size_text "bad size 'abc'" --sizes 1000,abc)
gto_bench_bad_input(size_trailing "bad size '12x'" --sizes 12x)
gto_bench_bad_input(size_negative "bad size '-5'" --sizes -5)
gto_bench_bad_input(size_empty "bad size ''" --sizes 1000,)
gto_bench_bad_input(size_huge "at most 2\\^28" --sizes 2^29)
gto_bench_bad_input(kernel "unknown kernel 'nosuch' \\(known: dynamic0" --kernels static0,nosuch)
gto_bench_bad_input(reps "bad --reps 0" --reps 0)
gto_bench_bad_input(option "unrecognised option '--frobnicate'" --frobnicate)

# Non-power-of-two sizes work; the CPU serial float product agrees with float64 (exit 0).
add_test(NAME bench_matreduce_cpu_only
  COMMAND bench_matreduce --cpu-only --sizes 1,2,1000,2^13,12345,65537 --reps 3)
set_tests_properties(bench_matreduce_cpu_only PROPERTIES
  PASS_REGULAR_EXPRESSION "all results within tolerance" FAIL_REGULAR_EXPRESSION "FAIL")
