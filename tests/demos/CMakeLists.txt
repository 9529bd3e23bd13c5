# The command-line tools: outputs checked end to end, bad usage refused with status 2.
if(NOT TARGET solve_edges)
  return()
endif()
set(expect_exit ${PROJECT_SOURCE_DIR}/tests/bench/expect_exit.cmake)

add_test(NAME solve_edges_csv
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:solve_edges> -DBACKEND=parallel
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/edges.csv -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/edges_out.csv
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_edges.cmake)
add_test(NAME solve_edges_csv_serial
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:solve_edges> -DBACKEND=serial
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/edges.csv -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/edges_out_serial.csv
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_edges.cmake)

# <tool>_bad_<name>: ARGS must exit with status 2 and print a message matching REGEX.
function(gto_tool_bad_input tool name regex)
  add_test(NAME ${tool}_bad_${name}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${tool}> "-DARGS=${ARGN}" -DEXPECT_RC=2
            "-DEXPECT_REGEX=${regex}" -P ${expect_exit})
endfunction()
gto_tool_bad_input(solve_edges backend "unknown backend 'gpu'" --backend gpu ${CMAKE_CURRENT_SOURCE_DIR}/edges.csv)
gto_tool_bad_input(solve_edges intervals "intervals = 1: must be in 2..4096" -n 1 ${CMAKE_CURRENT_SOURCE_DIR}/edges.csv)
gto_tool_bad_input(solve_edges header "header lacks column 'rho'" ${CMAKE_CURRENT_SOURCE_DIR}/no_rho.csv)
gto_tool_bad_input(solve_edges speed "--speed must be positive" --speed -2 ${CMAKE_CURRENT_SOURCE_DIR}/edges.csv)
gto_tool_bad_input(solve_edges option "unrecognised option '--frobnicate'" --frobnicate)
gto_tool_bad_input(bench_trajopt intervals "bad interval count '1'" --intervals 1,8)
gto_tool_bad_input(bench_trajopt backend "unknown backend 'gpu'" --backends serial,gpu)
gto_tool_bad_input(bench_trajopt reps "--reps must be at least 1" --reps 0)
gto_tool_bad_input(bench_trajopt starts0 "starts = 0: must be in 1..7 \\(0 only with dubinsWarmStart\\)" -k 0)
gto_tool_bad_input(solve_edges starts0 "starts = 0: must be in 1..7" -k 0 ${CMAKE_CURRENT_SOURCE_DIR}/edges.csv)
add_test(NAME solve_edges_help COMMAND solve_edges --help)
set_tests_properties(solve_edges_help PROPERTIES PASS_REGULAR_EXPRESSION "x0,y0,th0,x1,y1,th1,rho.*--backend")
# A small real run writes its JSON.
add_test(NAME bench_trajopt_small
  COMMAND bench_trajopt --backends serial,parallel --intervals 8,16 --batch-sizes 1,3 --batch-intervals 8
          --reps 1 --json ${CMAKE_CURRENT_BINARY_DIR}/bench_small.json)
set_tests_properties(bench_trajopt_small PROPERTIES PASS_REGULAR_EXPRESSION "parallel +16 +10")
# The analytic warm start as the only start, figures 1-2 skipped: one start per edge.
add_test(NAME bench_trajopt_warm_only
  COMMAND bench_trajopt --backends serial -k 0 --dubins-warm-start --intervals none --batch-sizes 5
          --batch-intervals 16 --reps 1)
set_tests_properties(bench_trajopt_warm_only PROPERTIES PASS_REGULAR_EXPRESSION "3 +serial +16 +5 .* 1\\.000\n")
